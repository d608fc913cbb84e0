// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// One calibration of a recorded session: which fits run, in which order, and what each uses.
// The CLI's `calibrate` and the GUI's wizard both go through here.
//   accelerometer  still poses -> bias, scale, misalignment (accelerometer_fit.h)
//   magnetometer   every sample -> hard and soft iron (magnetometer_fit.h); then, when an
//                  accelerometer calibration is at hand (this run's or the base profile's),
//                  the rotation to the accelerometer's axes (magnetometer_alignment.h)
//   gyroscope      still intervals -> bias and, from a long still stretch, the noise model
//                  (gyro_bias_fit.h); then, with an accelerometer calibration and turns between
//                  still poses, scale and misalignment (gyro_scale_fit.h)
// A refusal of a requested main fit is thrown (CalibrationRefused); the optional refinements
// (alignment, gyro scale) are skipped with the reason recorded, and the base profile's values
// for them are kept.

#include <optional>
#include <string>
#include <vector>

#include "imuwb/calib/accelerometer_fit.h"
#include "imuwb/calib/gyro_bias_fit.h"
#include "imuwb/calib/gyro_scale_fit.h"
#include "imuwb/calib/magnetometer_alignment.h"
#include "imuwb/calib/magnetometer_fit.h"

namespace imuwb::calib {

struct CalibrationRequest {
    bool magnetometer = false, accelerometer = false, gyroscope = false;
    // The shortest still stretch the gyro noise model is fitted from (fitGyroBias). Ten
    // minutes by default, so that beta has a chance; the wizard's timed still asks for less
    // and says that beta is then not resolved.
    double gyro_noise_min_seconds = 600.0;
    // The still poses to fit from, instead of those still_detection.h finds (the wizard's
    // poses, which its accelerometer step showed); indices into the samples.
    std::optional<std::vector<StillInterval>> still_intervals;
};

struct CalibrationRun {
    CalibrationProfile profile;  // the base with the fitted sections replaced
    std::optional<MagnetometerFit> magnetometer;
    std::optional<MagnetometerAlignmentFit> magnetometer_alignment;
    std::string magnetometer_alignment_skipped;  // why not, when requested but not fitted
    std::optional<AccelerometerFit> accelerometer;
    std::optional<GyroBiasFit> gyroscope;
    std::optional<GyroScaleFit> gyroscope_scale;
    std::string gyroscope_scale_skipped;
    std::size_t still_intervals = 0;
    std::optional<Vec3> turn_on_bias_radps;  // still_detection.h; nullopt: nothing was quiet
    bool passed = true;  // the magnetometer's quality gate (the one fit with a named gate)
    // The base's fits that were made against the accelerometer calibration this run replaced
    // and are kept unfitted ("magnetometer's alignment", "gyroscope's scale and misalignment"):
    // they hold in the old accelerometer's axes, not in the new one's.
    std::vector<std::string> fitted_to_replaced_accelerometer;
    // A gyro bias fitted over a base whose thermal section has a gyro curve: that curve, not
    // the bias, corrects every sample with a temperature (CalibrationProfile::thermal). A new
    // power-up's bias differs by its turn-on repeatability, the curve's shape (the drift with
    // temperature) does not: the curve is moved by `thermal_gyro_shift_radps` so that it gives
    // the fitted bias at the still samples' mean temperature `thermal_anchor_C`. Without a
    // temperature in those samples it cannot be, and `thermal_gyro_not_anchored` says so.
    std::optional<Vec3> thermal_gyro_shift_radps;
    double thermal_anchor_C = 0.0;
    bool thermal_gyro_not_anchored = false;
};

CalibrationRun runCalibration(const std::vector<ImuSample>& samples,
                              const CalibrationRequest& request,
                              const CalibrationProfile& base = {});

}  // namespace imuwb::calib
