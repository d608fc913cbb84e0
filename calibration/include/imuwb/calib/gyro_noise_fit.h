// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Gyro noise model fitted to the Allan variance of a long still recording (one axis):
//   AVAR(tau) = N^2 / tau                                   white rate noise (angle random walk)
//             + (2 ln 2 / pi) B^2                           bias instability (flicker floor)
//             + K^2 tau / 3                                 rate random walk
//             + AVAR_GM(tau; sigma, beta)                   first-order Gauss-Markov bias
//   AVAR_GM = (q T^2 / tau) [1 - (T / (2 tau)) (3 - 4 e^(-tau/T) + e^(-2 tau/T))], T = 1/beta,
//             q = 2 sigma^2 / T (continuous driving noise PSD)
// (IEEE Std 952-1997 annex C; the Gauss-Markov term as in El-Sheimy, Hou, Niu, IEEE TIM 57(1),
// 2008). Ceres fits log AVAR, so every octave weighs the same, each cluster count setting the
// weight of its point; parameters are kept positive by fitting their logarithms.

#include <vector>

#include "imuwb/calib/allan_deviation.h"
#include "imuwb/calib/calibration_refused.h"

namespace imuwb::calib {

struct GyroNoiseModel {
    double white_noise_radps_sqrthz = 0.0;      // N [rad/s/sqrt(Hz)] = ARW [rad/sqrt(s)]
    double bias_instability_radps = 0.0;        // B [rad/s]
    double rate_random_walk_radps_sqrts = 0.0;  // K [rad/s/sqrt(s)]
    double gm_sigma_radps = 0.0;                // stationary std of the Gauss-Markov bias
    double gm_beta_per_s = 0.0;                 // its inverse correlation time
    double fit_rms_log10 = 0.0;                 // residual of the fit, decades of AVAR
    // 1 / beta lies inside the Allan points' tau range (halved at both ends): otherwise the
    // Gauss-Markov term is not resolved by the record and beta means little.
    bool gm_resolved = false;
    // Standard deviations, from the covariance of the weighted log-AVAR fit (each point's weight
    // is its expected relative error, so the residuals have unit variance by construction).
    double white_noise_sigma = 0.0, bias_instability_sigma = 0.0, rate_random_walk_sigma = 0.0;
    double gm_sigma_sigma = 0.0, gm_beta_sigma = 0.0;
    // The EKF's process noise in continuous and discrete (at dt) form.
    double bias_driving_psd_radps2_per_hz() const {
        return 2.0 * gm_sigma_radps * gm_sigma_radps * gm_beta_per_s;
    }
    double discrete_bias_variance(double dt_s) const;
    double discrete_white_variance(double dt_s) const {
        return white_noise_radps_sqrthz * white_noise_radps_sqrthz / dt_s;
    }
};

double gyroNoiseAllanVariance(const GyroNoiseModel& model, double tau_s);
// Throws CalibrationRefused (magnetometer_fit.h) when there are too few Allan points.
GyroNoiseModel fitGyroNoise(const std::vector<AllanPoint>& adev);

}  // namespace imuwb::calib
