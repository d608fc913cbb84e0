// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// The calibration wizard's accelerometer step, without widgets: the user holds the board still
// in one orientation after another; still intervals are found in the data (still_detection.h),
// each one held for `hold_s` counts as a pose when it points at least 20 deg away from every
// pose before it, and from six poses on, bias, scale and misalignment are fitted
// (accelerometer_fit.h) after every new pose.

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "imuwb/calib/accelerometer_fit.h"

namespace imuwb::wizard {

struct AccelerometerStepOptions {
    double hold_s = 3.0;           // still this long makes a pose
    std::size_t pose_goal = 12;    // the six faces and six tilted poses
    double face_angle_rad = 0.35;  // within 20 deg of an axis counts as that face
    double redetect_interval_s = 0.25;
    // Still detection runs over all the step's samples at every redetect, so it sees at most
    // one sample per this interval: 300 000 samples (5 min at 1 kHz) took 136 ms, too long for
    // the GUI thread. The fit at the end takes every sample (samples()).
    double detection_interval_s = 0.005;
};

// The six faces, by the body axis that points down (along gravity): +X, -X, +Y, -Y, +Z, -Z.
inline constexpr std::array<const char*, 6> kFaceNames = {"+X down", "-X down", "+Y down",
                                                          "-Y down", "+Z down", "-Z down"};

struct AccelerometerPose {
    // Found on detectionSamples(), its means and indices over every sample (samples()): the
    // fit the step shows is the one the results keep (wizard_result.h).
    calib::StillInterval still;
    int face = -1;             // index into kFaceNames, -1 for a tilted pose
    double residual_mg = 0.0;  // |a_cal| - g with the current fit [mg]
};

class AccelerometerStep {
  public:
    explicit AccelerometerStep(const AccelerometerStepOptions& options = {});
    // Raw samples; non-finite ones are skipped, and so are samples not later than the last
    // one taken (a replay played over again).
    void add(const std::vector<ImuSample>& raw);
    void clear();

    const std::vector<ImuSample>& samples() const { return samples_; }
    // What the still detection sees: samples() thinned to one per detection_interval_s.
    const std::vector<ImuSample>& detectionSamples() const { return detection_; }
    const std::vector<AccelerometerPose>& poses() const { return poses_; }
    std::array<bool, 6> facesDone() const;
    std::size_t tiltedPoses() const;
    // Seconds the board has been still now (0 while it moves), and how long it still has to
    // be held for a new pose (nullopt when the current orientation is already a pose).
    double stillForSeconds() const { return still_for_s_; }
    std::optional<double> countdownSeconds() const;
    double progress() const;
    const std::optional<calib::AccelerometerFit>& fit() const { return fit_; }
    const std::string& refusal() const { return refusal_; }
    std::vector<std::string> hints() const;
    bool done() const;

  private:
    void redetect();
    bool isNewPose(const Vec3& mean_acc) const;
    calib::StillInterval atFullRate(const calib::StillInterval& thinned) const;
    AccelerometerStepOptions options_;
    std::vector<ImuSample> samples_, detection_;
    std::vector<AccelerometerPose> poses_;
    std::optional<calib::AccelerometerFit> fit_;
    std::string refusal_;
    double still_for_s_ = 0.0;
    bool current_is_new_ = true;
    double last_detect_t_ = -1e300;
};

}  // namespace imuwb::wizard
