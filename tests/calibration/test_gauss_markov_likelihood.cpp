// SPDX-License-Identifier: GPL-3.0-or-later
// Issue 13, point 6: the gyro beta's 95 % interval must hold the truth about 95 % of the time
// and the estimate must come near the Cramer-Rao bound sqrt(2 beta / L). Measured before: the
// Allan fit's beta +- 1.96 sigma held it in 85-91 % of 100 seeds, with a spread of 1.25-28x the
// bound (docs/calibration.md).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>

#include "gauss_markov_record.h"
#include "imuwb/calib/gauss_markov_likelihood.h"
#include "imuwb/calib/gyro_bias_fit.h"
#include "imuwb/frames.h"

using namespace imuwb;
using namespace imuwb::calib;
using imuwb::test_support::gaussMarkovRecord;

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

// The simulated calibrated board's gyro (sensor_model.cpp) at 20 Hz: white 0.01 deg/s/sqrt(Hz),
// Gauss-Markov sigma 0.02 deg/s, beta 1/200, 1/300, 1/400 per s; two hours at rest.
constexpr double kDt = 0.05, kHours = 2.0, kSigma = 0.02 * kDeg;
const Vec3 kBeta(1.0 / 200.0, 1.0 / 300.0, 1.0 / 400.0);

std::vector<ImuSample> stillRecord(unsigned seed) {
    const double white = 0.01 * kDeg / std::sqrt(kDt);
    std::vector<double> axes[3];
    for (int a = 0; a < 3; ++a)
        axes[a] = gaussMarkovRecord(kBeta(a), kSigma, white, kDt, kHours * 3600.0,
                                    seed * 3 + static_cast<unsigned>(a));
    std::vector<ImuSample> samples(axes[0].size());
    for (std::size_t i = 0; i < samples.size(); ++i) {
        samples[i].t_s = static_cast<double>(i) * kDt;
        samples[i].acc_mps2 = Vec3(0.0, 0.0, -kStandardGravity_mps2);
        samples[i].gyro_radps = Vec3(axes[0][i], axes[1][i], axes[2][i]) + Vec3(0.01, -0.02, 0.005);
    }
    return samples;
}

StillInterval wholeRecord(const std::vector<ImuSample>& samples) {
    StillInterval iv;
    iv.first = 0;
    iv.last = samples.size() - 1;
    iv.t_begin_s = samples.front().t_s;
    iv.t_end_s = samples.back().t_s;
    return iv;
}

}  // namespace

// What the profile says (its interval, or beta +- 1.96 sigma where it has none) over 40 seeds
// and three axes: 120 intervals, of which 95 % +- 2 standard errors (4 %) must hold the truth.
TEST(GaussMarkovLikelihood, TheProfilesBetaIntervalHoldsTheTruthAtItsLevel) {
    constexpr int kSeeds = 40;
    int held = 0, total = 0, below = 0, above = 0;
    double squared_relative_error[3] = {0, 0, 0};
    for (int seed = 1; seed <= kSeeds; ++seed) {
        const auto samples = stillRecord(static_cast<unsigned>(seed));
        const GyroBiasFit fit = fitGyroBias(samples, {wholeRecord(samples)}, 600.0);
        const auto noise = fit.noiseCalibration();
        ASSERT_TRUE(noise.has_value());
        for (int a = 0; a < 3; ++a) {
            const double beta = noise->gm_beta_per_s(a);
            const double low = noise->hasBetaInterval() ? noise->gm_beta_low_per_s(a)
                                                        : beta - 1.96 * noise->gm_beta_sigma(a);
            const double high = noise->hasBetaInterval() ? noise->gm_beta_high_per_s(a)
                                                         : beta + 1.96 * noise->gm_beta_sigma(a);
            held += low <= kBeta(a) && kBeta(a) <= high;
            below += kBeta(a) < low;
            above += kBeta(a) > high;
            ++total;
            squared_relative_error[a] += std::pow(beta / kBeta(a) - 1.0, 2) / kSeeds;
        }
    }
    const double coverage = static_cast<double>(held) / total;
    std::printf("interval coverage %d of %d (truth below %d, above %d)\n", held, total, below,
                above);
    EXPECT_GE(coverage, 0.91) << held << " of " << total;
    EXPECT_LE(coverage, 0.99) << held << " of " << total;
    // The spread against the bound, per axis; 40 seeds estimate it within about 11 %.
    for (int a = 0; a < 3; ++a) {
        const double bound = std::sqrt(2.0 / (kBeta(a) * kHours * 3600.0));
        const double ratio = std::sqrt(squared_relative_error[a]) / bound;
        std::printf("axis %d: RMS error / Cramer-Rao bound %.2f\n", a, ratio);
        EXPECT_LE(ratio, 1.45) << "axis " << a;
    }
}

TEST(GaussMarkovLikelihood, RecoversSigmaAndTheWhiteNoise) {
    const double beta = 1.0 / 100.0, white_density = 0.01 * kDeg, dt = 0.02;
    const auto x =
        gaussMarkovRecord(beta, kSigma, white_density / std::sqrt(dt), dt, 6.0 * 3600.0, 7);
    const GaussMarkovLikelihoodFit fit = fitGaussMarkovLikelihood(x, dt);
    EXPECT_TRUE(fit.resolved());
    EXPECT_LE(fit.beta_low_per_s, fit.beta_per_s);
    EXPECT_GE(fit.beta_high_per_s, fit.beta_per_s);
    EXPECT_NEAR(fit.beta_per_s, beta, 3.0 * fit.beta_sigma_per_s);
    EXPECT_NEAR(fit.sigma_radps, kSigma, 3.0 * fit.sigma_sigma_radps);
    EXPECT_GT(fit.sigma_sigma_radps, 0.0);
    EXPECT_NEAR(fit.white_noise_radps_sqrthz / white_density, 1.0, 0.1);
}

// Twenty minutes of a 400 s correlation time (three correlation times): the record tells beta
// only within a wide range, and the interval says so, never a small sigma. Over 20 seeds the
// interval spans at least a factor of 4 and holds the truth at least 17 times.
TEST(GaussMarkovLikelihood, AShortRecordGivesAWideIntervalThatHoldsTheTruth) {
    int held = 0;
    for (unsigned seed = 1; seed <= 20; ++seed) {
        const auto x = gaussMarkovRecord(1.0 / 400.0, kSigma, 0.01 * kDeg / std::sqrt(0.05), 0.05,
                                         1200.0, seed);
        const GaussMarkovLikelihoodFit fit = fitGaussMarkovLikelihood(x, 0.05);
        EXPECT_GT(fit.beta_high_per_s / fit.beta_low_per_s, 4.0) << "seed " << seed;
        held += fit.beta_low_per_s <= 1.0 / 400.0 && 1.0 / 400.0 <= fit.beta_high_per_s;
    }
    EXPECT_GE(held, 17);
}

TEST(GaussMarkovLikelihood, RefusesTooFewBlocksAndAConstantRecord) {
    EXPECT_THROW(fitGaussMarkovLikelihood(std::vector<double>(150, 0.1), 0.01), CalibrationRefused);
    EXPECT_THROW(fitGaussMarkovLikelihood(std::vector<double>(100000, 0.1), 0.01),
                 CalibrationRefused);
    std::vector<double> noise(100000);
    for (std::size_t i = 0; i < noise.size(); ++i) noise[i] = 1e-3 * std::sin(0.37 * i * i);
    EXPECT_THROW(fitGaussMarkovLikelihood(noise, 0.01, -1), CalibrationRefused);
    EXPECT_THROW(fitGaussMarkovLikelihood(noise, 0.01, 1001), CalibrationRefused);
    EXPECT_THROW(fitGaussMarkovLikelihood(noise, 0.01, 100, -1), CalibrationRefused);
    EXPECT_THROW(fitGaussMarkovLikelihood(noise, 0.01, 100, kMaxLikelihoodThreads + 1),
                 CalibrationRefused);
}

// A short correlation time (beta 0.5 /s, 2 s) in 20 minutes at 50 Hz: the record's 4000 blocks
// of 0.3 s (beta D = 0.15) blur it, so the block is shortened to what the record's own estimate
// needs, without a guess from another fit. Wilks' interval (no bootstrap) keeps the test short.
TEST(GaussMarkovLikelihood, AShortCorrelationTimeShortensTheBlock) {
    const double beta = 0.5, dt = 0.02;
    const auto x = gaussMarkovRecord(beta, kSigma, 0.01 * kDeg / std::sqrt(dt), dt, 1200.0, 3);
    const GaussMarkovLikelihoodFit fit = fitGaussMarkovLikelihood(x, dt, 0);
    EXPECT_LT(fit.block_s, 1200.0 / 4000.0);
    EXPECT_LE(fit.beta_mle_per_s * fit.block_s, 0.02 + 1e-12);
    EXPECT_TRUE(fit.resolved());
    EXPECT_LE(fit.beta_low_per_s, beta);
    EXPECT_GE(fit.beta_high_per_s, beta);
    EXPECT_NEAR(fit.beta_per_s / beta, 1.0, 0.3);
}

// A gyro whose bias hardly wanders (sigma 1/1000 of the white noise's at the block): the
// likelihood is flat in beta and its estimate anywhere, also where the block would be too long
// for it. A review of the block's rule: that estimate alone shortened the block to one sample
// (60 000 blocks, the slowdown the rule removed). The block is shortened only when the record
// shows the short correlation time, and never to more than 100 000 blocks.
TEST(GaussMarkovLikelihood, WhiteNoiseAloneKeepsTheBlock) {
    for (unsigned seed = 1; seed <= 4; ++seed) {
        const auto x = gaussMarkovRecord(1.0 / 200.0, 1e-3 * 0.01 * kDeg / std::sqrt(0.15),
                                         0.01 * kDeg / std::sqrt(0.01), 0.01, 600.0, seed);
        const GaussMarkovLikelihoodFit fit = fitGaussMarkovLikelihood(x, 0.01, 0);
        EXPECT_EQ(fit.blocks, 4000u) << "seed " << seed << ": beta " << fit.beta_mle_per_s;
    }
    // A multiple of 4000 samples whose interval times 4000 does not divide evenly in floating
    // point (97 samples per block, not 96.999...), the correlation time long against the block.
    const auto x = gaussMarkovRecord(1.0 / 2000.0, kSigma, 0.01 * kDeg / std::sqrt(0.05), 0.05,
                                     388000 * 0.05 + 0.01, 5);
    EXPECT_EQ(fitGaussMarkovLikelihood(x, 0.05, 0).blocks, 4000u);
}

// The bootstrap's replicates are fitted in parallel, each from its own seed: one thread and
// three give the same interval to the last bit.
TEST(GaussMarkovLikelihood, TheAnswerDoesNotDependOnTheThreads) {
    const auto x =
        gaussMarkovRecord(1.0 / 100.0, kSigma, 0.01 * kDeg / std::sqrt(0.05), 0.05, 1800.0, 11);
    const GaussMarkovLikelihoodFit one = fitGaussMarkovLikelihood(x, 0.05, 40, 1);
    const GaussMarkovLikelihoodFit three = fitGaussMarkovLikelihood(x, 0.05, 40, 3);
    EXPECT_EQ(one.beta_per_s, three.beta_per_s);
    EXPECT_EQ(one.beta_low_per_s, three.beta_low_per_s);
    EXPECT_EQ(one.beta_high_per_s, three.beta_high_per_s);
    EXPECT_EQ(one.likelihood_ratio_threshold_low, three.likelihood_ratio_threshold_low);
    EXPECT_EQ(one.likelihood_ratio_threshold_high, three.likelihood_ratio_threshold_high);
    EXPECT_NE(one.likelihood_ratio_threshold_low, 3.841458820694124);  // the bootstrap ran
}

// The interval is equal-tailed: the truth falls below it as often as above it, 2.5 % each.
// 300 records of ten correlation times (beta L = 12, 600 readings): with one threshold for both
// ends, Wilks' or the bootstrap's, the truth fell below in 10 and above in 1 (the bench: 17 and
// 0 of 300); the signed root calibrated at each end gives 6 and 6. Poisson(7.5) has 2 % below 3
// and 2.4 % above 13.
TEST(GaussMarkovLikelihood, TheTruthFallsBelowTheIntervalAsOftenAsAbove) {
    constexpr double kBetaShort = 1.0 / 100.0, kLength_s = 1200.0, kStep_s = 2.0;
    int below = 0, above = 0;
    for (unsigned seed = 1; seed <= 300; ++seed) {
        const auto x = gaussMarkovRecord(kBetaShort, kSigma, 0.01 * kDeg / std::sqrt(kStep_s),
                                         kStep_s, kLength_s, seed);
        const GaussMarkovLikelihoodFit fit = fitGaussMarkovLikelihood(x, kStep_s);
        below += kBetaShort < fit.beta_low_per_s;
        above += kBetaShort > fit.beta_high_per_s;
    }
    std::printf("truth below the interval %d, above %d of 300\n", below, above);
    EXPECT_GE(below, 3);
    EXPECT_LE(below, 13);
    EXPECT_GE(above, 3);
    EXPECT_LE(above, 13);
}

// The record's own Cramer-Rao bound: near the continuous-path bound sqrt(2 / (beta L)) when the
// white noise is negligible and the record long (beta L = 100; 0.139-0.144 over five seeds,
// against 0.141), far above it with white noise that hides the bias's wander, and refused for a
// parameter out of range.
TEST(GaussMarkovLikelihood, TheCramerRaoBoundOfARecord) {
    const double beta = 1.0 / 100.0, length_s = 10000.0, block_s = 2.0;
    const double continuous = std::sqrt(2.0 / (beta * length_s));
    const double quiet =
        gaussMarkovBetaCramerRao(length_s, block_s, kSigma, beta, 1e-4 * kSigma, 100);
    EXPECT_NEAR(quiet / continuous, 1.0, 0.08) << quiet << " against " << continuous;
    // White noise of 10 sigma per sqrt(Hz) is as strong as the bias at its corner frequency
    // (0.53-0.57 over five seeds, against 0.14).
    const double noisy =
        gaussMarkovBetaCramerRao(length_s, block_s, kSigma, beta, 10.0 * kSigma, 100);
    EXPECT_GT(noisy, 3.0 * quiet) << noisy << " against " << quiet;
    EXPECT_THROW(gaussMarkovBetaCramerRao(length_s, block_s, 0.0, beta, kSigma, 100),
                 CalibrationRefused);
    EXPECT_THROW(gaussMarkovBetaCramerRao(length_s, block_s, kSigma, beta, kSigma, 0),
                 CalibrationRefused);
    EXPECT_THROW(gaussMarkovBetaCramerRao(1.0, block_s, kSigma, beta, kSigma, 100),
                 CalibrationRefused);
}

// The estimate against an oracle that sees each record's bias path without white noise
// (gaussMarkovBetaOfPath), on the same 80 records of the calibrated gyro's y axis (beta L = 24):
// the spread of the maximum-likelihood estimate must stay within 1.25x the oracle's. Measured:
// 0.99x here (0.348 against 0.350, the bound 0.289); the Allan fit it replaced spread 4.8x the
// oracle's on the bench's seeds (docs/calibration.md). The oracle itself spreads 1.15-1.3x the
// Cramer-Rao bound at this length, which is why the bound is not the yardstick of one record.
TEST(GaussMarkovLikelihood, TheEstimateSpreadsAsLittleAsAnOracleDoes) {
    constexpr int kRecords = 80;
    const double beta = kBeta(1), white = 0.01 * kDeg / std::sqrt(kDt);
    const double block_s = kHours * 3600.0 / 4000.0;  // the likelihood's block (header)
    const auto every = static_cast<std::size_t>(std::lround(block_s / kDt));
    double fit_sum = 0.0, fit_sum2 = 0.0, oracle_sum = 0.0, oracle_sum2 = 0.0;
    for (int r = 0; r < kRecords; ++r) {
        std::vector<double> path;
        const std::vector<double> rate = gaussMarkovRecord(
            beta, kSigma, white, kDt, kHours * 3600.0, 7000u + static_cast<unsigned>(r), &path);
        const double fitted = fitGaussMarkovLikelihood(rate, kDt, 0).beta_mle_per_s / beta;
        std::vector<double> seen;
        for (std::size_t i = 0; i < path.size(); i += every) seen.push_back(path[i]);
        const double oracle = gaussMarkovBetaOfPath(seen, static_cast<double>(every) * kDt) / beta;
        fit_sum += fitted, fit_sum2 += fitted * fitted;
        oracle_sum += oracle, oracle_sum2 += oracle * oracle;
    }
    const auto sd = [](double sum, double sum2) {
        return std::sqrt(sum2 / kRecords - (sum / kRecords) * (sum / kRecords));
    };
    const double fit_sd = sd(fit_sum, fit_sum2), oracle_sd = sd(oracle_sum, oracle_sum2);
    std::printf(
        "spread of beta / truth over %d records: likelihood %.3f, oracle %.3f, bound %.3f\n",
        kRecords, fit_sd, oracle_sd, std::sqrt(2.0 / (beta * kHours * 3600.0)));
    EXPECT_LT(fit_sd, 1.25 * oracle_sd);
    EXPECT_THROW(gaussMarkovBetaOfPath({1.0, 2.0}, 1.0), CalibrationRefused);
    EXPECT_THROW(gaussMarkovBetaOfPath({1.0, 2.0, 3.0}, 0.0), CalibrationRefused);
}
