// SPDX-License-Identifier: GPL-3.0-or-later
#include <gtest/gtest.h>

#include <numbers>

#include "imuwb/orientation_error.h"
#include "imuwb/sim/simulator.h"
#include "imuwb/sim/trajectory.h"

using namespace imuwb;

namespace {
constexpr double kDeg = std::numbers::pi / 180.0;
}

TEST(Simulator, IdealStaticBoardReadsGravityAndTheEarthField) {
    sim::SimulationSpec spec;
    spec.scenario = "static";
    spec.duration_s = 1.0;
    spec.sensor_profile = "ideal";
    const auto out = sim::simulate(spec);
    ASSERT_EQ(out.session.samples.size(), 101u);
    for (std::size_t i = 0; i < out.session.samples.size(); ++i) {
        const ImuSample& s = out.session.samples[i];
        const Quat& q = out.session.truth[i];
        EXPECT_TRUE(s.acc_mps2.isApprox(specificForceAtRest_mps2(q), 1e-12));
        EXPECT_LT(s.gyro_radps.norm(), 1e-9);
        EXPECT_TRUE(s.mag_uT.isApprox(q.conjugate() * out.sensor.earth_field_ned_uT, 1e-12));
    }
}

TEST(Simulator, SameSeedSameSessionOtherSeedOtherSession) {
    sim::SimulationSpec spec;
    spec.scenario = "hover";
    spec.duration_s = 5.0;
    const auto a = sim::simulate(spec), b = sim::simulate(spec);
    spec.seed = 2;
    const auto c = sim::simulate(spec);
    for (std::size_t i = 0; i < a.session.samples.size(); ++i) {
        ASSERT_EQ(a.session.samples[i].acc_mps2, b.session.samples[i].acc_mps2);
        ASSERT_EQ(a.session.samples[i].gyro_radps, b.session.samples[i].gyro_radps);
    }
    EXPECT_NE(a.session.samples[300].gyro_radps, c.session.samples[300].gyro_radps);
}

TEST(Simulator, BodyRateIntegratesToTheTrueAttitude) {
    for (const auto& name : sim::scenarioNames()) {
        if (name == "static-long") continue;
        const auto traj = sim::makeTrajectory(name, 1);
        const double dt = 1e-3;
        Quat q = traj->at(0.0).attitude;
        for (double t = 0.0; t < 20.0 - 1e-9; t += dt) {
            const Vec3 w = traj->at(t + 0.5 * dt).rate_radps;  // midpoint rule
            q = (q *
                 Quat(Eigen::AngleAxisd(
                     w.norm() * dt, w.normalized().allFinite() ? w.normalized() : Vec3::UnitX())))
                    .normalized();
        }
        EXPECT_LT(orientationError(q, traj->at(20.0).attitude).total_rad, 0.05 * kDeg) << name;
    }
}

TEST(Simulator, PaperLinearAccelPushesWithAFewTenthsOfG) {
    const auto traj = sim::makeTrajectory("paper-linear-accel", 1);
    double peak = 0.0;
    for (double t = 0.0; t < 60.0; t += 0.01) {
        const auto m = traj->at(t);
        const Vec3 kinetic = m.attitude * m.specific_force_mps2 + gravityNed_mps2();
        peak = std::max(peak, kinetic.norm() / kStandardGravity_mps2);
        EXPECT_LT(eulerFromQuat(m.attitude).roll_rad, 1e-12);
    }
    EXPECT_GT(peak, 0.3);
    EXPECT_LT(peak, 0.51);
}

TEST(Simulator, TumbleCoversAllOrientationsOfGravity) {
    const auto traj = sim::makeTrajectory("tumble", 1);
    bool seen[6] = {};
    for (double t = 0.0; t < 120.0; t += 0.05) {
        const Vec3 down = traj->at(t).attitude.conjugate() * Vec3::UnitZ();
        for (int axis = 0; axis < 3; ++axis) {
            if (down(axis) > 0.8) seen[2 * axis] = true;
            if (down(axis) < -0.8) seen[2 * axis + 1] = true;
        }
    }
    for (int i = 0; i < 6; ++i)
        EXPECT_TRUE(seen[i]) << "axis " << i / 2 << (i % 2 ? " up" : " down");
}

TEST(Simulator, GaussMarkovBiasHasTheStationaryStatistics) {
    sim::SimulationSpec spec;
    spec.scenario = "static";
    spec.duration_s = 20000.0;
    spec.rate_hz = 10.0;
    const auto out = sim::simulate(spec);
    double sum2 = 0.0;
    for (const Vec3& b : out.session.true_gyro_bias_radps) {
        const double gm = b.x() - out.sensor.gyro.turn_on_bias_radps.x();
        sum2 += gm * gm;
    }
    const double sigma = std::sqrt(sum2 / out.session.true_gyro_bias_radps.size());
    // 20000 s is 100 correlation times of the x axis: the sample std is within ~20 %.
    EXPECT_NEAR(sigma / out.sensor.gyro.bias_sigma_radps.x(), 1.0, 0.3);
}

TEST(Simulator, RejectsBadSpecs) {
    sim::SimulationSpec spec;
    spec.scenario = "loop";
    EXPECT_THROW(sim::simulate(spec), std::invalid_argument);
    spec.scenario = "static";
    spec.rate_hz = 5000.0;
    EXPECT_THROW(sim::simulate(spec), std::invalid_argument);
    spec.rate_hz = 100.0;
    spec.sensor_profile = "perfect";
    EXPECT_THROW(sim::simulate(spec), std::invalid_argument);
}

TEST(Simulator, RawProfileHasCalibrationSizedErrors) {
    const auto m = sim::makeSensorModel("raw", 9);
    const double field = m.earth_field_ned_uT.norm();
    EXPECT_GE(m.mag.hard_iron_uT.norm(), 0.5 * field - 1e-9);
    EXPECT_LE(m.mag.hard_iron_uT.norm(), 3.0 * field + 1e-9);
    EXPECT_LE(m.acc.bias_mps2.cwiseAbs().maxCoeff(), 0.1 * kStandardGravity_mps2);
    EXPECT_LE((m.acc.scale - Vec3::Ones()).cwiseAbs().maxCoeff(), 0.05);
    EXPECT_TRUE(m.mag.soft_iron.isApprox(m.mag.soft_iron.transpose()));
}

TEST(Simulator, WorkbenchDemoPlaysItsPartsInTheWizardsOrder) {
    const auto demo = sim::makeTrajectory("workbench-demo", 1);
    const auto parts = demo->parts();
    ASSERT_EQ(parts.size(), 4u);
    const char* order[] = {"tumble", "six-pose", "static", "hover"};
    for (std::size_t i = 0; i < parts.size(); ++i) {
        EXPECT_EQ(parts[i].scenario, order[i]);
        // Each part keeps its own length; 3 s turns join them.
        const auto alone = sim::makeTrajectory(order[i], 1);
        EXPECT_NEAR(parts[i].end_s - parts[i].begin_s, alone->defaultDuration_s(), 1e-9);
        if (i > 0) {
            EXPECT_NEAR(parts[i].begin_s, parts[i - 1].end_s + 3.0, 1e-9);
        }
    }
    EXPECT_NEAR(demo->defaultDuration_s(), parts.back().end_s + 3.0, 1e-9);
    const sim::ScenarioPart still = sim::scenarioPart(*demo, "static");
    EXPECT_LT(demo->at(0.5 * (still.begin_s + still.end_s)).rate_radps.norm(), 1e-9);

    const auto tumble = sim::makeTrajectory("tumble", 1);
    ASSERT_EQ(tumble->parts().size(), 1u);
    EXPECT_EQ(tumble->parts()[0].scenario, "");
    EXPECT_THROW(sim::scenarioPart(*tumble, "hover"), std::invalid_argument);
}

TEST(Simulator, VibratingHoverFliesManoeuvresWithVibrationAndClipping) {
    sim::SimulationSpec spec;
    spec.scenario = "vibrating-hover";
    spec.rate_hz = 500.0;
    const sim::SimulatedSession s = sim::simulate(spec);
    const auto traj = sim::makeTrajectory("vibrating-hover", spec.seed);
    // Sustained kinetic acceleration: the 2 s mean of the horizontal acceleration exceeds
    // 2 m/s^2 somewhere (what no accelerometer-only tilt can tell from gravity).
    double sustained = 0.0, max_tilt = 0.0;
    for (double t0 = 10.0; t0 < 75.0; t0 += 1.0) {
        Vec3 mean = Vec3::Zero();
        for (int k = 0; k < 200; ++k) {
            const sim::MotionState m = traj->at(t0 + 0.01 * k);
            mean += (m.attitude * m.specific_force_mps2 + gravityNed_mps2()) / 200.0;
            max_tilt = std::max(max_tilt, std::acos((m.attitude * Vec3::UnitZ()).z()));
        }
        sustained = std::max(sustained, mean.head<2>().norm());
    }
    EXPECT_GT(sustained, 2.0);
    EXPECT_GT(max_tilt, 15.0 * kDeg);
    EXPECT_LT(max_tilt, 60.0 * kDeg);
    // Vibration of a few m/s^2 in the air, none on the ground before the motors start, and
    // three bursts that saturate the 16 g accelerometer.
    double on_ground = 0.0;
    std::size_t saturated = 0;
    for (std::size_t i = 1; i < s.session.samples.size(); ++i) {
        const ImuSample& smp = s.session.samples[i];
        const Vec3 clean = specificForceAtRest_mps2(s.session.truth[i]);
        if (smp.t_s < 2.5) on_ground = std::max(on_ground, (smp.acc_mps2 - clean).norm());
        if (smp.acc_mps2.cwiseAbs().maxCoeff() >= s.sensor.acc_range_mps2) ++saturated;
    }
    EXPECT_LT(on_ground, 0.2);
    EXPECT_GT(saturated, 50u);
    // The difference of two readings 20 ms apart: the motion itself changes little in that
    // time, the vibration (85-250 Hz) is as good as independent.
    double flight_vibration = 0.0;
    std::size_t n = 0;
    for (double t = 30.0; t < 35.0; t += 1e-3, ++n) {
        const sim::MotionState m = traj->at(t);
        const Vec3 kinetic = m.attitude * m.specific_force_mps2 + gravityNed_mps2();
        const sim::MotionState later = traj->at(t + 0.02);  // 50 Hz: the motion's own change
        flight_vibration += (kinetic - (later.attitude * later.specific_force_mps2 +
                                        gravityNed_mps2()))
                                .squaredNorm();
    }
    flight_vibration = std::sqrt(flight_vibration / n);
    EXPECT_GT(flight_vibration, 2.0);
    EXPECT_LT(flight_vibration, 12.0);
}
