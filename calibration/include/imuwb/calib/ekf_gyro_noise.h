// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// The EKF's gyro process noise from a profile's fitted noise model (gyro_noise_fit.h). The
// paper's state model drives the attitude with white rate noise and each axis's bias with a
// first-order Gauss-Markov process, which are the model's N, and sigma and beta:
//   gyro_noise_density = sqrt(mean_i N_i^2)   (the EKF has one white-noise density)
//   bias_beta_per_s(i) = beta_i,  bias_sigma_radps(i) = sigma_i
// Bias instability and rate random walk have no place in that state model and are left out.

#include <string>
#include <vector>

#include "imuwb/attitude_ekf.h"
#include "imuwb/calib/calibration_profile.h"

namespace imuwb::calib {

// Terms that are zero or not finite are left as they were; returns the parameter names
// (ekf_parameters.h) that were set.
std::vector<std::string> applyGyroNoiseModel(const GyroNoiseCalibration& noise,
                                             AttitudeEkfConfig& config);

}  // namespace imuwb::calib
