// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Cross-check of the Gauss-Markov beta (gyro_noise_fit.h) from the autocorrelation of the bias
// of a still gyro (one axis). A first-order Gauss-Markov process has the autocovariance
//   R(tau) = sigma^2 exp(-beta |tau|)
// (Gelb, Applied Optimal Estimation, 1974, table 3.8-1). The rate is averaged over blocks of
// about a twentieth of the correlation time (white noise then adds only at lag 0, which is not
// fitted), the mean removed, and R fitted with Ceres at lags 1 .. 3 correlation times, with a
// constant c0 that absorbs the bias of removing an estimated mean (about -2 sigma^2 / (beta L)
// for a record of length L).
// The statistical limit of either estimate: for an Ornstein-Uhlenbeck process observed for L
// seconds, var(beta) >= 2 beta / L (Cramer-Rao), a relative standard deviation of
// sqrt(2 / (beta L)): 24 % for 2 h at beta = 1/200 1/s.

#include <vector>

#include "imuwb/calib/calibration_refused.h"

namespace imuwb::calib {

struct BiasAutocorrelationFit {
    double sigma_radps = 0.0;
    double beta_per_s = 0.0;
    double offset_radps2 = 0.0;  // c0
    double block_s = 0.0;
    std::size_t lags = 0;
    double beta_cramer_rao_sigma_per_s = 0.0;  // sqrt(2 beta / L)
};

// `beta_guess_per_s` (the Allan fit's) sets the block length and the lags. Throws
// CalibrationRefused when the record is shorter than ten correlation times.
BiasAutocorrelationFit fitBiasAutocorrelation(const std::vector<double>& rate_radps, double dt_s,
                                              double beta_guess_per_s);

}  // namespace imuwb::calib
