// SPDX-License-Identifier: GPL-3.0-or-later
#include <gtest/gtest.h>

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
