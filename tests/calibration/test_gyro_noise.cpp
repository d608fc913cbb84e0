// SPDX-License-Identifier: GPL-3.0-or-later
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "imuwb/calib/gyro_bias_fit.h"
#include "imuwb/calib/gyro_noise_fit.h"
#include "imuwb/sim/simulator.h"

using namespace imuwb;
using namespace imuwb::calib;

TEST(AllanDeviation, WhiteNoiseFallsWithTheSquareRootOfTau) {
    // White rate noise of density N sampled at 100 Hz: ADEV(tau) = N / sqrt(tau).
    std::mt19937_64 rng(3);
    const double fs = 100.0, n_density = 0.002;
    std::normal_distribution<double> noise(0.0, n_density * std::sqrt(fs));
    std::vector<double> x(400000);
    for (double& v : x) v = noise(rng);
    const auto adev = overlappingAllanDeviation(x, 1.0 / fs);
    ASSERT_GE(adev.size(), 12u);
    for (const AllanPoint& a : adev) {
        if (a.tau_s > 100.0) break;
        EXPECT_NEAR(a.adev * std::sqrt(a.tau_s) / n_density, 1.0, 0.06) << "tau " << a.tau_s;
    }
    EXPECT_DOUBLE_EQ(adev[1].tau_s, 2.0 * adev[0].tau_s);
}

TEST(GyroNoiseFit, RecoversWhiteNoiseAndTheGaussMarkovBetaFromTwoHoursStill) {
    sim::SimulationSpec spec;
    spec.scenario = "static-long";
    spec.duration_s = 7200.0;
    spec.seed = 5;
    const auto sim = sim::simulate(spec);
    std::vector<double> x;
    x.reserve(sim.session.samples.size());
    for (const auto& s : sim.session.samples) x.push_back(s.gyro_radps.x());
    const GyroNoiseModel m = fitGyroNoise(overlappingAllanDeviation(x, 0.01));
    const sim::GyroErrors& g = sim.sensor.gyro;
    EXPECT_NEAR(m.white_noise_radps_sqrthz / g.noise_density_radps_sqrthz, 1.0, 0.05);
    // One 2 h realisation holds 36 correlation times of a 200 s process: over 24 fits (8 seeds,
    // 3 axes) the median beta error was 20 % (docs/calibration.md: the Cramer-Rao limit),
    // the Allan variance's own scatter near tau ~ T; this seed's error is 38 %.
    EXPECT_NEAR(m.gm_beta_per_s / g.beta_per_s.x(), 1.0, 0.5) << "beta " << m.gm_beta_per_s;
    EXPECT_NEAR(m.gm_sigma_radps / g.bias_sigma_radps.x(), 1.0, 0.25)
        << "sigma " << m.gm_sigma_radps;
    EXPECT_LT(m.fit_rms_log10, 0.1);
    EXPECT_GT(m.discrete_bias_variance(0.01), 0.0);
}

// Bug: on 12 h of seed 1 the fit started at the Allan minimum ended with the Gauss-Markov term
// mimicking white noise (beta at its upper bound, 2e5 times the truth). Now it restarts and
// reports whether the term is resolved.
TEST(GyroNoiseFit, ResolvesTheGaussMarkovTermOnTwelveHours) {
    sim::SimulationSpec spec;
    spec.scenario = "static-long";
    spec.duration_s = 12.0 * 3600.0;
    spec.seed = 1;
    const auto sim = sim::simulate(spec);
    std::vector<double> x;
    x.reserve(sim.session.samples.size());
    for (const auto& s : sim.session.samples) x.push_back(s.gyro_radps.x());
    const GyroNoiseModel m = fitGyroNoise(overlappingAllanDeviation(x, 0.01));
    EXPECT_TRUE(m.gm_resolved);
    // 144 correlation times: the Cramer-Rao limit is 12 %.
    EXPECT_NEAR(m.gm_beta_per_s / sim.sensor.gyro.beta_per_s.x(), 1.0, 0.36);
}

TEST(GyroNoiseFit, RefusesAShortRecording) {
    std::vector<double> x(40, 0.001);
    EXPECT_THROW(fitGyroNoise(overlappingAllanDeviation(x, 0.01)), CalibrationRefused);
}

// Bug: for a correlation time far beyond tau the Gauss-Markov term was evaluated as
// 1 - (3 - 4 e^-x + e^-2x) / 2x, which cancels to 0/0; the fit then logged non-finite
// residuals on every short record.
TEST(GyroNoiseModelTerms, LongCorrelationTimeIsFiniteAndLooksLikeARandomWalk) {
    GyroNoiseModel m;
    m.white_noise_radps_sqrthz = 1e-30;
    m.gm_sigma_radps = 1e-3;
    for (const double beta : {1e-7, 1e-5, 1e-3}) {
        m.gm_beta_per_s = beta;
        for (const double tau : {0.01, 1.0, 10.0}) {
            const double avar = gyroNoiseAllanVariance(m, tau);
            ASSERT_TRUE(std::isfinite(avar)) << beta << " " << tau;
            // tau << 1/beta: the driving noise q = 2 sigma^2 beta integrates to q tau / 3.
            const double q = 2.0 * m.gm_sigma_radps * m.gm_sigma_radps * beta;
            if (tau * beta < 1e-3) {
                EXPECT_NEAR(avar / (q * tau / 3.0), 1.0, 1e-3);
            }
        }
    }
    // Continuous where the series takes over (x = tau beta = 1e-2).
    m.gm_beta_per_s = 1.0;
    const double below = gyroNoiseAllanVariance(m, 1e-2 * (1.0 - 1e-9));
    const double above = gyroNoiseAllanVariance(m, 1e-2 * (1.0 + 1e-9));
    EXPECT_NEAR(below / above, 1.0, 1e-6);
}

// Bug: with no upper bounds a term that a short record does not constrain ran to exp(500).
TEST(GyroNoiseFit, ShortRecordGivesBoundedFiniteTerms) {
    std::mt19937_64 rng(11);
    std::normal_distribution<double> noise(0.0, 0.003 * std::sqrt(200.0));
    std::vector<double> x(8000);  // 40 s at 200 Hz
    for (double& v : x) v = noise(rng);
    const auto adev = overlappingAllanDeviation(x, 1.0 / 200.0);
    const GyroNoiseModel m = fitGyroNoise(adev);
    double max_adev = 0.0;
    for (const AllanPoint& a : adev) max_adev = std::max(max_adev, a.adev);
    for (const double v : {m.white_noise_radps_sqrthz, m.bias_instability_radps,
                           m.rate_random_walk_radps_sqrts, m.gm_sigma_radps, m.gm_beta_per_s})
        EXPECT_TRUE(std::isfinite(v));
    EXPECT_LE(m.bias_instability_radps, 100.0 * max_adev * 1.0001);
    EXPECT_LE(m.gm_sigma_radps, 100.0 * max_adev * 1.0001);
    EXPECT_NEAR(m.white_noise_radps_sqrthz / 0.003, 1.0, 0.15);
}

// Bug: `calibrate gyro` took 23 s on a 10-minute still recording and 4 s on a 40-minute one.
// The likelihood's block was shortened to 0.02 / beta of the Allan fit, whose Gauss-Markov term
// on a record of a few correlation times mimics white noise (2.9 and 18 /s on the simulator's
// x and z, the truth 1/200 to 1/400): one sample per block, 60 000 blocks instead of 4 000, each
// of them in every one of the bootstrap's hundreds of fits. The block follows the record's own
// estimate now.
TEST(GyroBiasFit, TheLikelihoodsBlockFollowsTheRecordNotTheAllanFitsBeta) {
    sim::SimulationSpec spec;
    spec.scenario = "static-long";
    spec.duration_s = 600.0;
    const auto sim = sim::simulate(spec);
    StillInterval whole;
    whole.last = sim.session.samples.size() - 1;
    whole.t_end_s = sim.session.samples.back().t_s;
    const GyroBiasFit fit = fitGyroBias(sim.session.samples, {whole});
    ASSERT_TRUE(fit.noise && fit.gauss_markov);
    const double default_block_s = whole.t_end_s / 4000.0;
    bool allan_beta_spurious = false;
    for (int a = 0; a < 3; ++a) {
        const GaussMarkovLikelihoodFit& l = (*fit.gauss_markov)[static_cast<std::size_t>(a)];
        const double allan_beta = (*fit.noise)[static_cast<std::size_t>(a)].gm_beta_per_s;
        allan_beta_spurious |= allan_beta * default_block_s > 0.02;
        EXPECT_GE(l.block_s, default_block_s * (1.0 - 1e-9)) << "axis " << a;
        EXPECT_LE(l.blocks, 4000u) << "axis " << a;
        // Short against the correlation time the record shows.
        EXPECT_LT(l.beta_mle_per_s * l.block_s, 0.02) << "axis " << a;
        EXPECT_LT(l.beta_per_s / sim.sensor.gyro.beta_per_s(a), 10.0) << "axis " << a;
    }
    // The case this test is about: the Allan fit's beta would have shortened the block.
    EXPECT_TRUE(allan_beta_spurious);
}
