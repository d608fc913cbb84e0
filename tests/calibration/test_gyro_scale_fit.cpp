// SPDX-License-Identifier: GPL-3.0-or-later
#include <gtest/gtest.h>

#include <numbers>

#include "imuwb/calib/accelerometer_fit.h"
#include "imuwb/calib/gyro_scale_fit.h"
#include "imuwb/sim/simulator.h"

using namespace imuwb;
using namespace imuwb::calib;

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

// Still poses joined by quarter turns about body Z only, with the board flat: gravity never
// changes direction in the body, so no scale is observable about X or Y.
std::vector<ImuSample> turnsAboutZOnly() {
    std::vector<ImuSample> samples;
    const double dt = 0.01;
    double t = 0.0;
    auto still = [&](double seconds) {
        for (int k = 0; k < static_cast<int>(seconds / dt); ++k) {
            ImuSample s;
            s.t_s = t;
            t += dt;
            s.acc_mps2 = Vec3(0.0, 0.0, -kStandardGravity_mps2);
            s.mag_uT = Vec3(25.0, 0.0, 43.0);
            samples.push_back(s);
        }
    };
    for (int pose = 0; pose < 8; ++pose) {
        still(3.0);
        for (int k = 0; k < 100; ++k) {
            ImuSample s;
            s.t_s = t;
            t += dt;
            s.acc_mps2 = Vec3(0.0, 0.0, -kStandardGravity_mps2);
            s.gyro_radps = Vec3(0.0, 0.0, 0.5 * std::numbers::pi);
            samples.push_back(s);
        }
    }
    still(3.0);
    return samples;
}

}  // namespace

class GyroScaleRecovery : public ::testing::TestWithParam<unsigned long> {};

TEST_P(GyroScaleRecovery, RecoversScaleAndMisalignmentFromSixPose) {
    sim::SimulationSpec spec;
    spec.scenario = "six-pose";
    spec.sensor_profile = "raw";
    spec.seed = GetParam();
    const auto sim = sim::simulate(spec);
    const auto still = detectStillIntervals(sim.session.samples);
    const AccelerometerFit acc = fitAccelerometer(still);
    const GyroScaleFit fit = fitGyroScale(sim.session.samples, still, acc.calibration);
    const sim::GyroErrors& truth = sim.sensor.gyro;
    // The simulated errors are large enough that the uncalibrated residual is far off.
    EXPECT_GT(fit.quality.residual_uncalibrated_deg, 1.0);
    EXPECT_LT(fit.quality.residual_rms_deg, 0.1);
    EXPECT_EQ(fit.quality.transitions, 13u);
    for (int i = 0; i < 3; ++i) {
        EXPECT_NEAR(fit.scale(i), truth.scale(i), 5e-4) << "axis " << i;
        EXPECT_GT(fit.scale_sigma(i), 0.0);
    }
    for (int i = 0; i < 6; ++i) {
        EXPECT_NEAR(fit.misalignment_rad(i), truth.misalignment_rad(i), 0.05 * kDeg) << i;
        EXPECT_GT(fit.misalignment_sigma_rad(i), 0.0);
    }
}

INSTANTIATE_TEST_SUITE_P(Seeds, GyroScaleRecovery, ::testing::Values(1ul, 2ul, 3ul));

TEST(GyroScaleRefusal, RotationAboutOneAxisOnly) {
    const auto samples = turnsAboutZOnly();
    const auto still = detectStillIntervals(samples);
    ASSERT_GE(still.size(), 8u);
    try {
        fitGyroScale(samples, still, AccelerometerCalibration{});
        FAIL() << "fitted a scale from turns about one axis";
    } catch (const CalibrationRefused& e) {
        EXPECT_NE(std::string(e.what()).find("no rotation about the X axis"), std::string::npos)
            << e.what();
    }
}

TEST(GyroScaleRefusal, TooFewTurns) {
    auto samples = turnsAboutZOnly();
    auto still = detectStillIntervals(samples);
    still.resize(3);
    EXPECT_THROW(fitGyroScale(samples, still, AccelerometerCalibration{}), CalibrationRefused);
}

TEST(GyroScaleRefusal, NaNInTheGyro) {
    sim::SimulationSpec spec;
    spec.scenario = "six-pose";
    spec.sensor_profile = "calibrated";
    auto sim = sim::simulate(spec);
    const auto still = detectStillIntervals(sim.session.samples);
    sim.session.samples[(still[0].last + still[1].first) / 2].gyro_radps.x() = std::nan("");
    try {
        fitGyroScale(sim.session.samples, still, AccelerometerCalibration{});
        FAIL() << "accepted NaN";
    } catch (const CalibrationRefused& e) {
        EXPECT_NE(std::string(e.what()).find("non-finite gyro"), std::string::npos) << e.what();
    }
}
