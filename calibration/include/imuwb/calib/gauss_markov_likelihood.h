// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// The gyro bias's first-order Gauss-Markov parameters (sigma, beta) by exact maximum
// likelihood from one still record (one axis), with a 95 % profile-likelihood interval on beta.
//
// Model: w(t) = mu + b(t) + white, db/dt = -beta b + driving noise of PSD q = 2 sigma^2 beta
// (Gelb, Applied Optimal Estimation, 1974, table 3.8-1), white noise of density N. The rate is
// averaged over blocks of length D; the block mean y_j = mu + I_j + v_j, with I_j the average
// of b over the block and v_j ~ N(0, N^2 / D). With x = beta D, phi = e^-x, b and I propagate
// from one block to the next exactly as
//   b_j = phi b_{j-1} + w1,  I_j = c b_{j-1} + w2,  c = (1 - phi) / x,
//   var w1 = sigma^2 (1 - phi^2), cov(w1, w2) = sigma^2 (1 - phi)^2 / x,
//   var w2 = 2 sigma^2 g(x) / x^2,  g(x) = x - 2 (1 - phi) + (1 - phi^2) / 2
// (the integrals of the Ornstein-Uhlenbeck transition over one block; g by its series below
// x = 0.1, where the closed form cancels). A scalar Kalman filter on b gives each innovation e_j
// and its variance S_j; the negative log-likelihood is sum (ln S_j + e_j^2 / S_j) / 2, minimised
// over (ln sigma, ln beta, ln sqrt(N^2/D), mu) with Ceres' gradient solver.
//
// Why not the Allan fit (gyro_noise_fit.h): its covariance treats the overlapping Allan points
// as nearly independent, so its interval on beta is too narrow, and its Gauss-Markov term trades
// with bias instability when the record is short (issue 13, point 6; docs/calibration.md). The
// likelihood is the data's own, so its estimate approaches the Cramer-Rao bound. The interval is
// {beta : 2 (l(beta_hat) - l_profile(beta)) <= c}: Wilks' c = 3.84 (chi^2 with one degree of
// freedom) is only asymptotic, and the estimate is skewed, so each end has its own c, from a
// parametric bootstrap of the equal-tailed signed-root test at that end
// (gauss_markov_likelihood.cpp). Measured coverage: docs/calibration.md.

#include <cstddef>
#include <cstdint>
#include <vector>

#include "imuwb/calib/calibration_refused.h"

namespace imuwb::calib {

struct GaussMarkovLikelihoodFit {
    double sigma_radps = 0.0;  // stationary standard deviation of the bias
    double sigma_sigma_radps = 0.0;
    // The maximum-likelihood estimate less its bias in ln beta (from the bootstrap below),
    // kept inside the interval; and the estimate as it came.
    double beta_per_s = 0.0;
    double beta_mle_per_s = 0.0;
    // The 95 % profile-likelihood interval. Where the likelihood does not fall by half its end's
    // threshold (below) before the searched range ends (beta between 0.1 / L and 0.5 / D), that
    // side is the range's end and the interval is open on it.
    double beta_low_per_s = 0.0, beta_high_per_s = 0.0;
    bool beta_low_closed = false, beta_high_closed = false;
    // The likelihood-ratio thresholds of the interval's low and high end: the square of the
    // signed root's 97.5 % and 2.5 % quantiles over replicates simulated at that end
    // (gauss_markov_likelihood.cpp); Wilks' 3.84 without the bootstrap.
    double likelihood_ratio_threshold_low = 3.841458820694124;
    double likelihood_ratio_threshold_high = 3.841458820694124;
    // The interval's half width in ln beta over 1.96, times beta: a symmetric summary.
    double beta_sigma_per_s = 0.0;
    double white_noise_radps_sqrthz = 0.0;
    double mean_radps = 0.0;  // mu
    double block_s = 0.0;
    std::size_t blocks = 0;
    double record_s = 0.0;
    double negative_log_likelihood = 0.0;
    bool resolved() const { return beta_low_closed && beta_high_closed; }
};

// The most threads fitGaussMarkovLikelihood takes.
inline constexpr int kMaxLikelihoodThreads = 256;

// `rate_radps`: one axis of a still record, evenly sampled at dt_s. The blocks are 1/4000 of the
// record, shortened to one fiftieth of the correlation time the record's own estimate shows
// (gauss_markov_likelihood.cpp); the estimate starts from a scan of the profile likelihood.
// Throws CalibrationRefused when the record has fewer than 200 blocks' worth of samples or is
// constant, when `bootstrap_replicates` is outside 0..1000, or `threads` outside
// 0..kMaxLikelihoodThreads. `bootstrap_replicates` (0 = Wilks' threshold and no bias correction)
// sets how many records are simulated at an end, per calibration round, to calibrate the
// interval; they are fitted on `threads` threads (0: one per core), with the same answer on any
// number.
GaussMarkovLikelihoodFit fitGaussMarkovLikelihood(const std::vector<double>& rate_radps,
                                                  double dt_s, int bootstrap_replicates = 100,
                                                  int threads = 0);

// The Cramer-Rao bound on ln beta: the smallest standard deviation of beta / beta_true - 1 an
// unbiased estimate can have from a still record of `record_s` seconds, read in blocks of
// `block_s`, with mu, sigma and the white noise unknown as well: sqrt((I^-1)_{beta beta}), I the
// Fisher information of the block means (the mean of the observed information at the true
// parameters over `replicates` records simulated from the model, 1..10000; with 100 the bound
// varied by +-2 % over seeds at beta L = 100). The often quoted sqrt(2 / (beta L)) is the
// bound for an Ornstein-Uhlenbeck path seen continuously, without white noise and with a known
// mean (Kutoyants, Statistical Inference for Ergodic Diffusion Processes, 2004). For a MEMS gyro
// the two differ by a few per cent (white noise well below the bias at its corner frequency);
// white noise that hides the bias's wander raises this one far above it. Block means lose no
// information worth the name while block_s << 1 / beta. Throws CalibrationRefused for a
// parameter outside those ranges.
double gaussMarkovBetaCramerRao(double record_s, double block_s, double sigma_radps,
                                double beta_per_s, double white_radps_sqrthz, int replicates,
                                std::uint64_t seed = 1);

// The oracle's estimate: beta of a path of the bias itself, seen without white noise at interval
// dt_s, by the exact autoregression with a free mean, phi = sum (b_j - m)(b_{j-1} - m) /
// sum (b_{j-1} - m)^2, beta = -ln phi / dt (Gelb's Gauss-Markov sampled exactly). No estimate from
// the gyro's readings can know the path better, so its spread over simulated records, whose paths
// are known, is what the records themselves allow: at beta L = 18-24 it is 1.15-1.30x the
// Cramer-Rao bound (docs/calibration.md). For benchmarks and tests; throws CalibrationRefused for
// fewer than three points or a non-positive dt_s.
double gaussMarkovBetaOfPath(const std::vector<double>& path, double dt_s);

}  // namespace imuwb::calib
