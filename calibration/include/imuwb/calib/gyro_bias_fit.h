// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Gyro bias from still data: the sample-weighted mean rate over the still intervals
// (still_detection.h), its standard deviation from the scatter of the samples, and, when one
// still stretch is long enough, the noise model of its Allan deviation (gyro_noise_fit.h) and
// the Gauss-Markov bias by exact likelihood (gauss_markov_likelihood.h), which is what the
// profile's sigma and beta are: its interval on beta is honest, the Allan fit's is not.

#include <array>
#include <optional>
#include <vector>

#include "imuwb/calib/bias_autocorrelation.h"
#include "imuwb/calib/calibration_profile.h"
#include "imuwb/calib/calibration_refused.h"
#include "imuwb/calib/gauss_markov_likelihood.h"
#include "imuwb/calib/gyro_noise_fit.h"
#include "imuwb/calib/still_detection.h"

namespace imuwb::calib {

struct GyroBiasFit {
    GyroCalibration calibration;  // bias with sigma; scale 1 (not estimated from still data)
    std::size_t still_samples = 0;
    double still_seconds = 0.0;
    // Per axis, from the longest still interval when it lasts at least min_noise_seconds.
    std::optional<std::array<GyroNoiseModel, 3>> noise;
    // Per axis, from the same stretch, when it holds enough blocks for the likelihood.
    std::optional<std::array<GaussMarkovLikelihoodFit, 3>> gauss_markov;
    // The cross-check of each axis's beta (bias_autocorrelation.h), when the record allows it.
    std::optional<std::array<BiasAutocorrelationFit, 3>> beta_cross_check;
    // The noise models in the profile's form: white noise, bias instability and rate random walk
    // from the Allan fit, the Gauss-Markov sigma and beta from the likelihood where it ran.
    std::optional<GyroNoiseCalibration> noiseCalibration() const;
};

// Throws CalibrationRefused when no still interval is found.
GyroBiasFit fitGyroBias(const std::vector<ImuSample>& samples,
                        const std::vector<StillInterval>& still, double min_noise_seconds = 600.0);

}  // namespace imuwb::calib
