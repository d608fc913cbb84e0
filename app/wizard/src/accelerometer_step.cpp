// SPDX-License-Identifier: GPL-3.0-or-later
#include "imuwb/wizard/accelerometer_step.h"

#include <algorithm>
#include <cmath>

#include "imuwb/wizard/counted.h"

namespace imuwb::wizard {

namespace {
constexpr double kStillWindow_s = 1.0;

int faceOf(const Vec3& mean_acc, double max_angle_rad) {
    // At rest the accelerometer reads the reaction to gravity: the axis pointing down is -a.
    const Vec3 down = -mean_acc.normalized();
    for (int axis = 0; axis < 3; ++axis) {
        if (down(axis) > std::cos(max_angle_rad)) return 2 * axis;
        if (down(axis) < -std::cos(max_angle_rad)) return 2 * axis + 1;
    }
    return -1;
}
}  // namespace

AccelerometerStep::AccelerometerStep(const AccelerometerStepOptions& options) : options_(options) {}

void AccelerometerStep::clear() {
    samples_.clear();
    detection_.clear();
    poses_.clear();
    fit_.reset();
    refusal_.clear();
    still_for_s_ = 0.0;
    current_is_new_ = true;
    last_detect_t_ = -1e300;
}

void AccelerometerStep::add(const std::vector<ImuSample>& raw) {
    for (const ImuSample& s : raw) {
        if (!s.acc_mps2.allFinite() || !s.gyro_radps.allFinite()) continue;
        if (!samples_.empty() && !(s.t_s > samples_.back().t_s)) continue;  // replayed again
        samples_.push_back(s);
        // 0.9: a 200 Hz stream's steps of 4.9999 ms keep every sample.
        if (detection_.empty() ||
            s.t_s - detection_.back().t_s >= 0.9 * options_.detection_interval_s)
            detection_.push_back(s);
    }
    if (detection_.empty()) return;
    if (std::abs(detection_.back().t_s - last_detect_t_) < options_.redetect_interval_s) return;
    last_detect_t_ = detection_.back().t_s;
    redetect();
}

bool AccelerometerStep::isNewPose(const Vec3& mean_acc) const {
    for (const AccelerometerPose& p : poses_) {
        const double c = p.still.mean_acc_mps2.normalized().dot(mean_acc.normalized());
        if (std::acos(std::clamp(c, -1.0, 1.0)) <
            calib::AccelerometerFitOptions{}.distinct_pose_angle_rad)
            return false;
    }
    return true;
}

calib::StillInterval AccelerometerStep::atFullRate(const calib::StillInterval& thinned) const {
    auto time = [](const ImuSample& s, double t) { return s.t_s < t; };
    const auto first = std::lower_bound(samples_.begin(), samples_.end(), thinned.t_begin_s, time);
    auto last = std::lower_bound(first, samples_.end(), thinned.t_end_s, time);
    if (last == samples_.end()) --last;
    return calib::summariseStill(samples_, static_cast<std::size_t>(first - samples_.begin()),
                                 static_cast<std::size_t>(last - samples_.begin()));
}

void AccelerometerStep::redetect() {
    calib::StillDetectionOptions detection;
    detection.window_s = kStillWindow_s;
    detection.min_duration_s = kStillWindow_s;
    const std::vector<calib::StillInterval> still =
        calib::detectStillIntervals(detection_, detection);
    const std::size_t poses_before = poses_.size();
    poses_.clear();
    still_for_s_ = 0.0;
    current_is_new_ = true;
    for (std::size_t i = 0; i < still.size(); ++i) {
        const calib::StillInterval& s = still[i];
        const bool ongoing =
            i + 1 == still.size() && detection_.back().t_s - s.t_end_s < kStillWindow_s;
        const bool is_new = isNewPose(s.mean_acc_mps2);
        if (ongoing) {
            still_for_s_ = s.t_end_s - s.t_begin_s;
            current_is_new_ = is_new;
        }
        if (s.t_end_s - s.t_begin_s < options_.hold_s) continue;
        if (!is_new) continue;
        poses_.push_back({atFullRate(s), faceOf(s.mean_acc_mps2, options_.face_angle_rad), 0.0});
        if (ongoing) current_is_new_ = false;
    }
    if (poses_.size() < calib::AccelerometerFitOptions{}.min_poses) {
        fit_.reset();
        return;
    }
    if (poses_.size() != poses_before || !fit_) {
        std::vector<calib::StillInterval> intervals;
        for (const AccelerometerPose& p : poses_) intervals.push_back(p.still);
        try {
            fit_ = calib::fitAccelerometer(intervals);
            refusal_.clear();
        } catch (const calib::CalibrationRefused& e) {
            fit_.reset();
            refusal_ = e.what();
        }
    }
    if (!fit_) return;
    calib::CalibrationProfile with_fit;
    with_fit.accelerometer = fit_->calibration;
    const calib::Corrector correct(with_fit);
    for (AccelerometerPose& p : poses_) {
        ImuSample s;
        s.acc_mps2 = p.still.mean_acc_mps2;
        p.residual_mg =
            (correct(s).acc_mps2.norm() - kStandardGravity_mps2) / kStandardGravity_mps2 * 1000.0;
    }
}

std::array<bool, 6> AccelerometerStep::facesDone() const {
    std::array<bool, 6> done{};
    for (const AccelerometerPose& p : poses_)
        if (p.face >= 0) done[static_cast<std::size_t>(p.face)] = true;
    return done;
}

std::size_t AccelerometerStep::tiltedPoses() const {
    std::size_t n = 0;
    for (const AccelerometerPose& p : poses_) n += p.face < 0;
    return n;
}

std::optional<double> AccelerometerStep::countdownSeconds() const {
    if (still_for_s_ <= 0.0 || !current_is_new_) return std::nullopt;
    return std::max(0.0, options_.hold_s - still_for_s_);
}

double AccelerometerStep::progress() const {
    std::size_t faces = 0;
    for (const bool f : facesDone()) faces += f;
    const std::size_t tilted_goal = options_.pose_goal > 6 ? options_.pose_goal - 6 : 0;
    const std::size_t counted = faces + std::min(tiltedPoses(), tilted_goal);
    return options_.pose_goal == 0 ? 1.0 : std::min(1.0, double(counted) / options_.pose_goal);
}

bool AccelerometerStep::done() const { return progress() >= 1.0 && fit_.has_value(); }

std::vector<std::string> AccelerometerStep::hints() const {
    if (done()) return {"all poses taken and fitted: go on to the gyro"};
    std::vector<std::string> out;
    if (const auto c = countdownSeconds())
        out.push_back("hold still: " + std::to_string(static_cast<int>(std::ceil(*c))) +
                      " s more for this pose");
    else if (still_for_s_ > 0.0)
        out.push_back("this orientation is taken: turn the board to a new one");
    const auto faces = facesDone();
    for (std::size_t i = 0; i < faces.size(); ++i)
        if (!faces[i])
            out.push_back(std::string("lay the board with the ") + kFaceNames[i] +
                          " (within 20 deg), and hold it still");
    const std::size_t tilted_goal = options_.pose_goal > 6 ? options_.pose_goal - 6 : 0;
    if (tiltedPoses() < tilted_goal)
        out.push_back("tilt it between faces (about 45 deg) and hold: " +
                      counted(tilted_goal - tiltedPoses(), "more tilted pose"));
    if (!refusal_.empty()) out.push_back("fit: " + refusal_);
    return out;
}

}  // namespace imuwb::wizard
