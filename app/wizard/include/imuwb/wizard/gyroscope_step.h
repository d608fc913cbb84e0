// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// The calibration wizard's gyro step, without widgets: a timed still recording. It starts when
// asked, restarts when the board moves (a rate 0.1 rad/s away from the recording's mean rate,
// which is the bias, or the accelerometer leaving its starting direction by more than 2 deg), and
// when the time is up gives the bias, the overlapping Allan deviation of each axis
// (allan_deviation.h) and the noise model fitted to it (gyro_noise_fit.h, through gyro_bias_fit.h),
// with beta and whether the record resolves it. The recording stops by itself when the time is up;
// the fit is a separate call, finish(), because for hours of data it takes seconds and the GUI runs
// it on a worker thread.

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "imuwb/calib/allan_deviation.h"
#include "imuwb/calib/gyro_bias_fit.h"

namespace imuwb::wizard {

class GyroscopeStep {
  public:
    static constexpr double kMaxRate_radps = 0.1;
    static constexpr double kMaxTilt_rad = 0.035;  // 2 deg
    // The longest recording: all its samples are kept (80 bytes each: 1.2 GB for 4 h at
    // 1 kHz).
    static constexpr double kMaxDuration_s = 4.0 * 3600.0;
    // Starts (or restarts) a still recording of `duration_s` seconds of sample time.
    void start(double duration_s);
    // Raw samples; non-finite ones and ones not later than the last taken are skipped.
    void add(const std::vector<ImuSample>& raw);
    void clear();

    bool recording() const { return recording_; }
    // The time is up and the fit has not run yet.
    bool readyToFit() const { return complete_ && !fit_ && refusal_.empty(); }
    // Fits the recording (readyToFit() must hold); touches nothing add() reads while
    // recording() is false.
    void finish();
    double durationSeconds() const { return duration_s_; }
    double recordedSeconds() const;
    double progress() const;
    // How many times the board moved and the recording started again, and the last reason.
    int restarts() const { return restarts_; }
    const std::string& lastRestartReason() const { return restart_reason_; }
    const std::vector<ImuSample>& samples() const { return samples_; }

    // After the recording: the bias and noise fit, and the Allan points of each axis.
    const std::optional<calib::GyroBiasFit>& fit() const { return fit_; }
    const std::array<std::vector<calib::AllanPoint>, 3>& allan() const { return allan_; }
    const std::string& refusal() const { return refusal_; }
    bool done() const { return fit_.has_value(); }
    // Whether the noise model goes into the profile: only from a record as long as the
    // calibration library asks for (CalibrationRequest::gyro_noise_min_seconds, ten minutes).
    // A shorter one still shows its Allan deviation and white noise, but its Gauss-Markov term
    // is indistinguishable from white noise and its beta means nothing.
    bool noiseModelForProfile() const;
    std::vector<std::string> hints() const;

  private:
    std::vector<ImuSample> samples_;
    Vec3 gyro_sum_ = Vec3::Zero();  // of samples_
    bool recording_ = false, complete_ = false;
    double duration_s_ = 60.0;
    int restarts_ = 0;
    std::string restart_reason_, refusal_;
    std::optional<calib::GyroBiasFit> fit_;
    std::array<std::vector<calib::AllanPoint>, 3> allan_;
};

}  // namespace imuwb::wizard
