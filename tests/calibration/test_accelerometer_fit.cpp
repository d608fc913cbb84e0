// SPDX-License-Identifier: GPL-3.0-or-later
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "imuwb/calib/accelerometer_fit.h"
#include "imuwb/sim/simulator.h"

using namespace imuwb;
using namespace imuwb::calib;

namespace {

constexpr double kMg = kStandardGravity_mps2 / 1000.0;
constexpr double kDeg = std::numbers::pi / 180.0;

sim::SimulatedSession rawSixPose(unsigned long seed) {
    sim::SimulationSpec spec;
    spec.scenario = "six-pose";
    spec.sensor_profile = "raw";
    spec.seed = seed;
    return sim::simulate(spec);
}

}  // namespace

TEST(StillDetection, FindsTheFourteenPosesOfSixPose) {
    const auto sim = rawSixPose(1);
    const auto intervals = detectStillIntervals(sim.session.samples);
    EXPECT_EQ(intervals.size(), 14u);
    for (const auto& iv : intervals) {
        EXPECT_GE(iv.t_end_s - iv.t_begin_s, 2.0);
        EXPECT_LT(iv.mean_gyro_radps.norm(), 0.1);
    }
}

class AccelerometerRecovery : public ::testing::TestWithParam<unsigned long> {};

TEST_P(AccelerometerRecovery, RecoversBiasScaleAndMisalignment) {
    const auto sim = rawSixPose(GetParam());
    const AccelerometerFit fit = fitAccelerometer(detectStillIntervals(sim.session.samples));
    const sim::AccelErrors& truth = sim.sensor.acc;
    const AccelerometerCalibration& c = fit.calibration;
    EXPECT_EQ(fit.quality.parameters, 9)
        << "AIC 6: " << fit.quality.aic_6 << ", 9: " << fit.quality.aic_9;
    EXPECT_LT((c.bias_mps2 - truth.bias_mps2).cwiseAbs().maxCoeff(), 1.0 * kMg);
    EXPECT_LT((c.scale - truth.scale).cwiseAbs().maxCoeff(), 0.0005);
    EXPECT_LT((c.misalignment_rad - truth.misalignment_rad).cwiseAbs().maxCoeff(), 0.05 * kDeg);
    EXPECT_LT(fit.quality.residual_rms_mg, 1.0);
    for (int i = 0; i < 3; ++i) EXPECT_GT(c.bias_sigma_mps2(i), 0.0);
}

INSTANTIATE_TEST_SUITE_P(Seeds, AccelerometerRecovery, ::testing::Values(1ul, 2ul, 3ul));

TEST(AccelerometerFit, ChoosesSixParametersWithoutMisalignment) {
    // Poses of an accelerometer with bias and scale only: AIC must not pay for misalignment.
    std::vector<StillInterval> poses;
    const Vec3 bias(0.2, -0.1, 0.3), scale(1.02, 0.98, 1.01);
    for (int i = 0; i < 14; ++i) {
        const double z = -1.0 + 2.0 * (i + 0.5) / 14.0, r = std::sqrt(1.0 - z * z), phi = i * 2.4;
        const Vec3 f = kStandardGravity_mps2 * Vec3(r * std::cos(phi), r * std::sin(phi), z);
        StillInterval iv;
        iv.mean_acc_mps2 = f.cwiseQuotient(scale) + bias +
                           Vec3(1e-4 * std::sin(7.0 * i), 1e-4 * std::cos(3.0 * i), 0.0);
        poses.push_back(iv);
    }
    const AccelerometerFit fit = fitAccelerometer(poses);
    EXPECT_EQ(fit.quality.parameters, 6)
        << "AIC 6: " << fit.quality.aic_6 << ", 9: " << fit.quality.aic_9;
    EXPECT_LT((fit.calibration.bias_mps2 - bias).norm(), 1e-3);
    // The misalignment held constant is not part of the problem's conditioning.
    EXPECT_TRUE(std::isfinite(fit.quality.condition_number));
    EXPECT_LT(fit.quality.condition_number, 100.0);
}

TEST(AccelerometerFit, RefusesTooFewPosesNamingTheMissingAxes) {
    const auto sim = rawSixPose(1);
    auto intervals = detectStillIntervals(sim.session.samples);
    intervals.resize(3);  // level, upside down, nose up
    try {
        fitAccelerometer(intervals);
        FAIL() << "fitted three poses";
    } catch (const CalibrationRefused& e) {
        const std::string what = e.what();
        EXPECT_NE(what.find("only 3 distinct still poses (need 6)"), std::string::npos) << what;
        EXPECT_NE(what.find("no samples with the +Y axis pointing along gravity"),
                  std::string::npos)
            << what;
    }
}

TEST(AccelerometerFit, RefusesNaN) {
    auto intervals = detectStillIntervals(rawSixPose(1).session.samples);
    intervals[4].mean_acc_mps2.x() = std::numeric_limits<double>::quiet_NaN();
    EXPECT_THROW(fitAccelerometer(intervals), CalibrationRefused);
}

// A new user's walk: `simulate --scenario six-pose --duration 45` (8 poses) was fitted with the
// 9-parameter model, which 8 equations cannot determine: misalignment 8.6 deg off the truth,
// every sigma 0.0000, "residual 0.000 mg", passed. A model is a candidate only with poses to
// spare (AICc, defined for poses > parameters + 1), and no sigma is 0 for want of a residual.
TEST(AccelerometerFit, FewPosesDoNotBuyTheNineParameterModelOrZeroSigmas) {
    const auto sim = rawSixPose(1);
    const auto all = detectStillIntervals(sim.session.samples);
    ASSERT_EQ(all.size(), 14u);
    for (const std::size_t kept : {6u, 7u, 8u, 9u, 10u}) {
        // The first `kept` poses of six-pose: the six faces first, then the tilted ones.
        const std::vector<StillInterval> poses(all.begin(), all.begin() + kept);
        const AccelerometerFit fit = fitAccelerometer(poses);
        EXPECT_EQ(fit.quality.parameters, 6) << kept << " poses";
        const AccelerometerCalibration& c = fit.calibration;
        for (int i = 0; i < 3; ++i) {
            EXPECT_GT(c.bias_sigma_mps2(i), 0.0) << kept << " poses, axis " << i;
            EXPECT_GT(c.scale_sigma(i), 0.0) << kept << " poses, axis " << i;
        }
    }
    // Eleven and more: the nine-parameter model is a candidate (chosen with the fourteen,
    // RecoversBiasScaleAndMisalignment); with ten it is not.
    const std::vector<StillInterval> eleven(all.begin(), all.begin() + 11),
        ten(all.begin(), all.begin() + 10);
    EXPECT_TRUE(std::isfinite(fitAccelerometer(eleven).quality.aic_9));
    EXPECT_FALSE(std::isfinite(fitAccelerometer(ten).quality.aic_9));
}

// A new user's walk: the times of a six-pose recording shifted by +1000 s from row 4000 on (a
// board that stopped sending, or a file joined from two) gave "1056.2 s still (5633
// samples)": the gap counted as rest, the window lengths came from the mean step (13 times
// the real one), and `calibrate gyro` fitted its noise model through it. No still interval
// spans a gap; the rest is found as without it.
TEST(StillDetection, AGapInTheTimesIsNoRest) {
    const auto sim = rawSixPose(1);
    std::vector<ImuSample> gapped = sim.session.samples;
    for (std::size_t i = 4000; i < gapped.size(); ++i) gapped[i].t_s += 1000.0;
    const auto plain = detectStillIntervals(sim.session.samples);
    const auto intervals = detectStillIntervals(gapped);
    double plain_still_s = 0.0, still_s = 0.0;
    for (const auto& iv : plain) plain_still_s += iv.t_end_s - iv.t_begin_s;
    for (const auto& iv : intervals) {
        EXPECT_FALSE(iv.first < 4000 && iv.last >= 4000)
            << "an interval spans the gap: " << iv.t_begin_s << " .. " << iv.t_end_s << " s";
        EXPECT_LT(iv.t_end_s - iv.t_begin_s, 60.0);
        still_s += iv.t_end_s - iv.t_begin_s;
    }
    EXPECT_GE(intervals.size(), plain.size());
    EXPECT_NEAR(still_s, plain_still_s, 3.0);
}
