// SPDX-License-Identifier: GPL-3.0-or-later
#include "imuwb/wizard/gyroscope_step.h"

#include <cmath>
#include <cstdio>
#include <numbers>

#include "imuwb/calib/calibration_run.h"

namespace imuwb::wizard {

void GyroscopeStep::start(double duration_s) {
    clear();
    duration_s_ = std::clamp(duration_s, 1.0, kMaxDuration_s);
    recording_ = true;
}

void GyroscopeStep::clear() {
    samples_.clear();
    gyro_sum_.setZero();
    recording_ = complete_ = false;
    restarts_ = 0;
    restart_reason_.clear();
    refusal_.clear();
    fit_.reset();
    for (auto& a : allan_) a.clear();
}

double GyroscopeStep::recordedSeconds() const {
    return samples_.size() < 2 ? 0.0 : samples_.back().t_s - samples_.front().t_s;
}

double GyroscopeStep::progress() const {
    if (fit_) return 1.0;
    return std::min(1.0, recordedSeconds() / duration_s_);
}

void GyroscopeStep::add(const std::vector<ImuSample>& raw) {
    if (!recording_) return;
    for (const ImuSample& s : raw) {
        if (!s.gyro_radps.allFinite() || !s.acc_mps2.allFinite()) continue;
        if (!samples_.empty() && !(s.t_s > samples_.back().t_s)) continue;  // replayed again
        std::string moved;
        char text[96];
        // The rate against the recording's own mean, not against zero: the mean is the bias,
        // and a cheap gyro turns on with up to +-20 deg/s of it (still_detection.h).
        const double rate = samples_.empty()
                                ? 0.0
                                : (s.gyro_radps - gyro_sum_ / static_cast<double>(samples_.size()))
                                      .cwiseAbs()
                                      .maxCoeff();
        if (rate > kMaxRate_radps) {
            std::snprintf(text, sizeof text, "the board turned (%.1f °/s)",
                          rate * 180.0 / std::numbers::pi);
            moved = text;
        } else if (!samples_.empty()) {
            const double c = samples_.front().acc_mps2.normalized().dot(s.acc_mps2.normalized());
            const double tilt = std::acos(std::clamp(c, -1.0, 1.0));
            if (tilt > kMaxTilt_rad) {
                std::snprintf(text, sizeof text, "the board tilted (%.1f deg)",
                              tilt * 180.0 / 3.141592653589793);
                moved = text;
            }
        }
        if (!moved.empty()) {
            if (!samples_.empty()) {
                ++restarts_;
                restart_reason_ = moved + ": the recording started again";
            }
            samples_.clear();
            gyro_sum_.setZero();
            continue;
        }
        samples_.push_back(s);
        gyro_sum_ += s.gyro_radps;
        if (recordedSeconds() >= duration_s_) {
            recording_ = false;
            complete_ = true;
            return;
        }
    }
}

void GyroscopeStep::finish() {
    if (!readyToFit()) return;
    calib::StillInterval whole;
    whole.first = 0;
    whole.last = samples_.size() - 1;
    whole.t_begin_s = samples_.front().t_s;
    whole.t_end_s = samples_.back().t_s;
    Vec3 acc = Vec3::Zero(), gyro = Vec3::Zero(), mag = Vec3::Zero();
    std::size_t readings = 0;  // a slower magnetometer's zeros between readings are none
    for (const ImuSample& s : samples_) {
        acc += s.acc_mps2;
        gyro += s.gyro_radps;
        if (s.hasMagnetometerReading()) {
            mag += s.mag_uT;
            ++readings;
        }
    }
    const double n = static_cast<double>(samples_.size());
    whole.mean_acc_mps2 = acc / n;
    whole.mean_gyro_radps = gyro / n;
    whole.mean_mag_uT = readings > 0 ? Vec3(mag / static_cast<double>(readings)) : Vec3::Zero();
    const double tau0 = recordedSeconds() / (n - 1.0);
    for (int axis = 0; axis < 3; ++axis) {
        std::vector<double> rate;
        rate.reserve(samples_.size());
        for (const ImuSample& s : samples_) rate.push_back(s.gyro_radps(axis));
        allan_[static_cast<std::size_t>(axis)] = calib::overlappingAllanDeviation(rate, tau0);
    }
    try {
        // The whole recording is the noise record: the user chose its length.
        fit_ = calib::fitGyroBias(samples_, {whole}, 0.9 * duration_s_);
    } catch (const calib::CalibrationRefused& e) {
        refusal_ = e.what();
    }
}

bool GyroscopeStep::noiseModelForProfile() const {
    return fit_ && fit_->noise &&
           recordedSeconds() >= calib::CalibrationRequest{}.gyro_noise_min_seconds;
}

std::vector<std::string> GyroscopeStep::hints() const {
    std::vector<std::string> out;
    if (fit_) {
        out.push_back("recorded: bias and noise fitted");
        if (fit_->noise && !noiseModelForProfile()) {
            out.push_back(
                "the noise model goes into the profile from a record of ten minutes or more; "
                "this one gives the bias and the white noise shown (beta needs an hour or "
                "more)");
        } else if (fit_->noise) {
            bool resolved = true;
            if (fit_->gauss_markov)
                for (const auto& l : *fit_->gauss_markov) resolved = resolved && l.resolved();
            else
                for (const auto& m : *fit_->noise) resolved = resolved && m.gm_resolved;
            if (!resolved)
                out.push_back(
                    "beta is not resolved by a record this short (its 95 % interval is open at "
                    "one end): record for longer, an hour or more");
        }
        return out;
    }
    if (!refusal_.empty()) out.push_back("fit: " + refusal_);
    if (!recording_) {
        out.push_back("lay the board down where nothing shakes it, then start the recording");
        return out;
    }
    out.push_back("keep the board still; do not touch the table");
    if (!restart_reason_.empty()) out.push_back(restart_reason_);
    return out;
}

}  // namespace imuwb::wizard
