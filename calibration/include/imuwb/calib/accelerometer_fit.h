// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Accelerometer bias, scale and misalignment from still poses (model in
// calibration_profile.h): a_cal = T K (a_raw - b), |a_cal| = g for the mean reading of every
// still pose. Two models, fitted with Ceres and chosen by the Akaike information criterion
// AIC = n ln(RSS / n) + 2 p: 6 parameters (bias, scale) or 9 (plus misalignment).

#include <string>
#include <vector>

#include "imuwb/calib/calibration_profile.h"
#include "imuwb/calib/calibration_refused.h"
#include "imuwb/calib/still_detection.h"

namespace imuwb::calib {

struct AccelerometerFitOptions {
    double gravity_mps2 = kStandardGravity_mps2;
    std::size_t min_poses = 6;
    double distinct_pose_angle_rad = 0.35;  // 20 deg between poses that count as distinct
};

struct AccelerometerQuality {
    std::size_t poses = 0;
    int parameters = 0;  // 6 or 9, the model chosen
    // AICc of the 6- and 9-parameter models; infinite where undefined (n <= p + 1: 6 or 7
    // poses for the six), and aic_9 also when fewer than 11 distinct poses make the nine no
    // candidate.
    double aic_6 = 0.0, aic_9 = 0.0;
    double residual_rms_mg = 0.0;
    double condition_number = 0.0;  // column-scaled J^T J
    std::vector<std::string> gaps;  // axes never pointing along gravity
};

struct AccelerometerFit {
    AccelerometerCalibration calibration;
    AccelerometerQuality quality;
};

// Throws CalibrationRefused for NaN, too few distinct still poses (naming the missing axes),
// or a fit that does not converge.
AccelerometerFit fitAccelerometer(const std::vector<StillInterval>& poses,
                                  const AccelerometerFitOptions& options = {});

}  // namespace imuwb::calib
