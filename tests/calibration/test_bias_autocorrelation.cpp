// SPDX-License-Identifier: GPL-3.0-or-later
#include <gtest/gtest.h>

#include "gauss_markov_record.h"
#include "imuwb/calib/bias_autocorrelation.h"
#include "imuwb/calib/gyro_noise_fit.h"

using namespace imuwb::calib;

using imuwb::test_support::gaussMarkovRecord;

// With 360 correlation times the Cramer-Rao limit is 7 %: both estimates land within 25 %.
TEST(BiasAutocorrelation, AgreesWithTheAllanFitOnALongRecord) {
    const double beta = 1.0 / 100.0, sigma = 3.5e-4, dt = 0.1;
    const auto x = gaussMarkovRecord(beta, sigma, 5e-4, dt, 36000.0, 3);
    const GyroNoiseModel allan = fitGyroNoise(overlappingAllanDeviation(x, dt));
    const BiasAutocorrelationFit fit = fitBiasAutocorrelation(x, dt, allan.gm_beta_per_s);
    EXPECT_NEAR(fit.beta_per_s, beta, 0.25 * beta);
    EXPECT_NEAR(allan.gm_beta_per_s, beta, 0.25 * beta);
    EXPECT_NEAR(fit.sigma_radps, sigma, 0.25 * sigma);
    EXPECT_NEAR(fit.beta_cramer_rao_sigma_per_s / fit.beta_per_s, std::sqrt(2.0 / 360.0), 0.02);
    EXPECT_GT(allan.gm_beta_sigma, 0.0);
    EXPECT_GT(allan.white_noise_sigma, 0.0);
}

TEST(BiasAutocorrelation, RefusesARecordShorterThanTenCorrelationTimes) {
    const auto x = gaussMarkovRecord(1.0 / 300.0, 3.5e-4, 5e-4, 0.1, 1800.0, 1);
    EXPECT_THROW(fitBiasAutocorrelation(x, 0.1, 1.0 / 300.0), CalibrationRefused);
}
