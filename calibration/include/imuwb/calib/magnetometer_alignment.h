// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// The rotation R between the magnetometer's and the accelerometer's axes (model in
// calibration_profile.h: m_cal = R W (m_raw - b)). The ellipsoid fit cannot see it (|R v| =
// |v|); the dip angle can: wherever the board points, the angle between gravity and the earth's
// field is the same, so for every quasi-static sample i
//   r_i = d_i . R m_i / |m_i| - sin(dip)
// with d_i the calibrated accelerometer's down direction (-f / |f|, frames.h) and m_i the
// magnetometer after hard and soft iron. Ceres fits R (rotation vector, 3) and the dip (1) with a
// Huber loss of 1 deg. At most a few samples per pair of (field cell, gravity cell) on the
// 100-cell sphere are kept, spread evenly over that pair's samples, so that a long rest in one
// attitude cannot dominate. Observable only
// when gravity takes many directions in the body (a tumble, or the still poses of the accelerometer
// calibration); refused otherwise.

#include <string>
#include <vector>

#include "imuwb/calib/calibration_profile.h"
#include "imuwb/calib/calibration_refused.h"

namespace imuwb::calib {

struct MagnetometerAlignmentOptions {
    double gravity_mps2 = kStandardGravity_mps2;
    double max_acc_norm_error = 0.02;  // fraction of g: more means the board is accelerating
    double max_rate_radps = 1.0;       // faster turns carry centripetal acceleration
    // Subtracted from the raw rate before it is compared with max_rate_radps: a turn-on bias
    // of 25 deg/s per axis is 0.76 rad/s (runCalibration passes the best estimate it has).
    Vec3 gyro_bias_radps = Vec3::Zero();
    std::size_t min_samples = 30;
    std::size_t samples_per_cell = 8;
    double min_gravity_coverage_pct = 20.0;  // of the 100 cells
    double huber_delta_rad = 0.0175;
};

struct MagnetometerAlignmentQuality {
    std::size_t samples_in = 0, samples_used = 0;
    double dip_deg = 0.0, dip_sigma_deg = 0.0;
    double residual_rms_deg = 0.0;            // of the dip, after the fit
    double residual_unaligned_rms_deg = 0.0;  // with R = 1
    double gravity_coverage_pct = 0.0;
    double condition_number = 0.0;
    std::string loss = "huber(1 deg)";
};

struct MagnetometerAlignmentFit {
    Vec3 alignment_rad = Vec3::Zero();
    Vec3 alignment_sigma_rad = Vec3::Zero();
    MagnetometerAlignmentQuality quality;
};

// `samples` raw; `magnetometer` supplies b and W (its alignment is ignored), `accelerometer`
// corrects the accelerometer. Throws CalibrationRefused for too few quasi-static samples or too
// little variety of attitude.
MagnetometerAlignmentFit fitMagnetometerAlignment(const std::vector<ImuSample>& samples,
                                                  const MagnetometerCalibration& magnetometer,
                                                  const AccelerometerCalibration& accelerometer,
                                                  const MagnetometerAlignmentOptions& options = {});

}  // namespace imuwb::calib
