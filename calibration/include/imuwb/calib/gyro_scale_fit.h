// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Gyro scale and misalignment from the rotations between still poses (model in
// calibration_profile.h; method of imu_tk, Tedaldi, Pretto, Menegatti, "A robust and easy to
// implement method for IMU calibration without external equipments", ICRA 2014, sec. IV-B):
// between two consecutive still poses i and j the calibrated gyro, integrated,
//   R_ij = prod_k exp([T K (w_k - b_ij)]x dt_k)          (body-frame increments, frames.h)
// must carry the measured gravity direction of pose i onto that of pose j:
//   r_ij = R_ij^T u_i - u_j,   u = the calibrated accelerometer's mean, normalised.
// The bias b_ij is the mean of the two poses' raw gyro means (a still gyro reads its bias), so a
// bias that drifts between poses is followed. The rotation about gravity is invisible in one
// pair, so the problem is observable only when the board turned about all three axes; Ceres
// fits the 9 parameters with a Huber loss of 2 deg so that one bumped transition cannot pull it.

#include <vector>

#include "imuwb/calib/calibration_profile.h"
#include "imuwb/calib/calibration_refused.h"
#include "imuwb/calib/still_detection.h"

namespace imuwb::calib {

struct GyroScaleFitOptions {
    std::size_t min_transitions = 6;
    double max_motion_s = 30.0;              // a longer gap between poses is not used
    double min_rotation_per_axis_rad = 1.5;  // summed over the transitions, each body axis
    double huber_delta_rad = 0.035;
};

struct GyroScaleQuality {
    std::size_t transitions = 0;
    double residual_rms_deg = 0.0;           // gravity direction, after the fit
    double residual_uncalibrated_deg = 0.0;  // the same with K = 1, T = 1
    double condition_number = 0.0;
    Vec3 rotation_per_axis_deg = Vec3::Zero();
    std::string loss = "huber(2 deg)";
};

struct GyroScaleFit {
    Vec3 scale = Vec3::Ones();
    Vec3 scale_sigma = Vec3::Zero();
    Vec6 misalignment_rad = Vec6::Zero();
    Vec6 misalignment_sigma_rad = Vec6::Zero();
    GyroScaleQuality quality;
};

// `still` in time order (detectStillIntervals); `accelerometer` corrects the poses' gravity
// directions (an uncalibrated accelerometer's tilt errors would show up as gyro scale).
// Throws CalibrationRefused for NaN, too few transitions, or too little rotation about an axis
// (naming it).
GyroScaleFit fitGyroScale(const std::vector<ImuSample>& samples,
                          const std::vector<StillInterval>& still,
                          const AccelerometerCalibration& accelerometer,
                          const GyroScaleFitOptions& options = {});

}  // namespace imuwb::calib
