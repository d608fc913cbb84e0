// SPDX-License-Identifier: GPL-3.0-or-later
// Issue 13, point 2: a cheap MEMS gyro turns on with a bias of up to +-20 deg/s (MPU-6050),
// and the still detection compared the raw rate, bias included, with 0.1 rad/s: at 7 deg/s it
// found no still pose at all. Every fit that needs stillness must work up to 25 deg/s per axis.
#include <gtest/gtest.h>

#include "imuwb/calib/calibration_run.h"
#include "imuwb/calib/still_detection.h"
#include "imuwb/sim/simulator.h"
#include "sensor_truth.h"

using namespace imuwb;
using namespace imuwb::calib;
using imuwb::sensor_truth::trueAccelerometer;

namespace {

constexpr double kMg = kStandardGravity_mps2 / 1000.0;

sim::SimulatedSession rawSession(const std::string& scenario, double bias_dps,
                                 unsigned long seed = 1) {
    sim::SimulationSpec spec;
    spec.scenario = scenario;
    spec.sensor_profile = "raw";
    spec.seed = seed;
    spec.gyro_turn_on_bias_dps = bias_dps;
    return sim::simulate(spec);
}

// The true bias (turn-on and Gauss-Markov) averaged over the session.
Vec3 meanTrueBias(const Session& session) {
    Vec3 sum = Vec3::Zero();
    for (const Vec3& b : session.true_gyro_bias_radps) sum += b;
    return sum / static_cast<double>(session.true_gyro_bias_radps.size());
}

}  // namespace

class TurnOnBias : public ::testing::TestWithParam<double> {};

TEST_P(TurnOnBias, SixPoseFindsEveryPoseAndTheBias) {
    const auto sim = rawSession("six-pose", GetParam());
    const auto still = detectStillIntervals(sim.session.samples);
    EXPECT_EQ(still.size(), 14u);
    const auto bias = estimateTurnOnBias(sim.session.samples);
    ASSERT_TRUE(bias.has_value());
    const Vec3 truth = meanTrueBias(sim.session);
    EXPECT_LT((*bias - truth).cwiseAbs().maxCoeff(), 0.05 * kRadPerDeg);
}

TEST_P(TurnOnBias, SixPoseCalibratesWithinTheReadmeTolerances) {
    const auto sim = rawSession("six-pose", GetParam());
    CalibrationRequest request;
    request.accelerometer = request.gyroscope = true;
    const CalibrationRun run = runCalibration(sim.session.samples, request);
    ASSERT_TRUE(run.accelerometer.has_value());
    const AccelerometerCalibration& a = run.accelerometer->calibration;
    EXPECT_LT((a.bias_mps2 - sim.sensor.acc.bias_mps2).cwiseAbs().maxCoeff(), 1.0 * kMg);
    EXPECT_LT((a.scale - sim.sensor.acc.scale).cwiseAbs().maxCoeff(), 0.0005);
    ASSERT_TRUE(run.gyroscope_scale.has_value()) << run.gyroscope_scale_skipped;
    EXPECT_LT((run.gyroscope_scale->scale - sim.sensor.gyro.scale).cwiseAbs().maxCoeff(), 0.0005);
    const Vec3 bias_truth = meanTrueBias(sim.session);
    EXPECT_LT((run.gyroscope->calibration.bias_radps - bias_truth).cwiseAbs().maxCoeff(),
              0.05 * kRadPerDeg);
}

TEST_P(TurnOnBias, TumbleAlignsTheMagnetometer) {
    const auto sim = rawSession("tumble", GetParam());
    CalibrationProfile base;
    base.accelerometer = trueAccelerometer(sim.sensor);
    CalibrationRequest request;
    request.magnetometer = true;
    const CalibrationRun run = runCalibration(sim.session.samples, request, base);
    ASSERT_TRUE(run.magnetometer_alignment.has_value()) << run.magnetometer_alignment_skipped;
    EXPECT_LT((run.magnetometer_alignment->alignment_rad - sim.sensor.mag.alignment_rad).norm(),
              0.1 * kRadPerDeg);
}

// Measured: `calibrate gyro` on the tumble (no rest but its first seconds) took 2.4 s of its
// constant-rate turning for rest and wrote a bias 4.4-4.9 deg/s off, with sigmas of
// 0.009-0.07 deg/s, and exit 0 (the robust filter then had 40 deg of error). The real rest at
// its start (2.1 s) must be found, and the bias written must hold within what it says of itself.
TEST_P(TurnOnBias, ATumbleIsNotTakenForRest) {
    const auto sim = rawSession("tumble", GetParam());
    const Vec3 truth = meanTrueBias(sim.session);
    CalibrationRequest request;
    request.gyroscope = true;
    const CalibrationRun run = runCalibration(sim.session.samples, request);
    ASSERT_TRUE(run.gyroscope.has_value());
    EXPECT_GT(run.gyroscope->still_seconds, 1.5);
    EXPECT_LT(run.gyroscope->still_seconds, 3.0);
    const GyroCalibration& g = run.gyroscope->calibration;
    for (int k = 0; k < 3; ++k)
        EXPECT_LT(std::abs(g.bias_radps(k) - truth(k)),
                  3.0 * g.bias_sigma_radps(k) + 0.1 * kRadPerDeg)
            << "axis " << k << ": " << g.bias_radps(k) / kRadPerDeg << " +- "
            << g.bias_sigma_radps(k) / kRadPerDeg << " deg/s, truth " << truth(k) / kRadPerDeg;
}

INSTANTIATE_TEST_SUITE_P(DegPerSecond, TurnOnBias, ::testing::Values(0.0, 5.0, 12.0, 25.0));

// Stillness is the absence of change, not a small rate: a slow turn about the vertical leaves
// the accelerometer unchanged and the gyro's spread small, and still is not still.
TEST(TurnOnBias, SlowTurnAboutTheVerticalIsNotStill) {
    std::vector<ImuSample> samples;
    const Vec3 bias = Vec3(1.0, -1.0, 1.0) * 20.0 * kRadPerDeg;
    const double dt = 0.01;
    double t = 0.0;
    auto segment = [&](double seconds, double yaw_rate_dps) {
        for (int k = 0; k < static_cast<int>(seconds / dt); ++k) {
            ImuSample s;
            s.t_s = t;
            t += dt;
            s.acc_mps2 = Vec3(0.0, 0.0, -kStandardGravity_mps2);
            s.gyro_radps = bias + Vec3(0.0, 0.0, yaw_rate_dps * kRadPerDeg);
            samples.push_back(s);
        }
    };
    segment(10.0, 0.0);
    segment(10.0, 4.0);  // a turntable's slow turn
    segment(10.0, 0.0);
    const auto still = detectStillIntervals(samples);
    ASSERT_EQ(still.size(), 2u);
    EXPECT_LE(still[0].t_end_s, 10.5);
    EXPECT_GE(still[1].t_begin_s, 19.5);
}

// A PX4 log's magnetometer reads on few samples, zero between (flight_log_session.cpp): a
// still interval's mean field is the readings', not diluted by the zeros.
TEST(StillDetection, MeanFieldIgnoresSamplesWithoutAReading) {
    std::vector<ImuSample> samples(500);
    for (std::size_t k = 0; k < samples.size(); ++k) {
        samples[k].t_s = 0.01 * static_cast<double>(k);
        samples[k].acc_mps2 = Vec3(0.0, 0.0, -kStandardGravity_mps2);
        if (k % 10 == 0) samples[k].mag_uT = Vec3(20.0, 0.0, 40.0);
    }
    const StillInterval iv = summariseStill(samples, 0, samples.size() - 1);
    EXPECT_TRUE(iv.mean_mag_uT.isApprox(Vec3(20.0, 0.0, 40.0), 1e-12));
}

TEST(TurnOnBias, OutOfRangeBiasIsRefusedBySimulator) {
    sim::SimulationSpec spec;
    spec.gyro_turn_on_bias_dps = 150.0;
    EXPECT_THROW(sim::simulate(spec), std::invalid_argument);
}
