// SPDX-License-Identifier: GPL-3.0-or-later
// Issue 13, point 4: gyro and accelerometer bias against temperature, on the simulator's
// thermal-soak (a still raw board warming from 5 to 55 deg C over 40 min with a known cubic
// bias per axis). Targets: after compensation the gyro bias within 0.01 deg/s and the
// accelerometer within 0.5 mg of the truth over the range.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "imuwb/calib/calibration_run.h"
#include "imuwb/calib/thermal_fit.h"
#include "imuwb/sim/simulator.h"

using namespace imuwb;
using namespace imuwb::calib;

namespace {
constexpr double kMg = kStandardGravity_mps2 / 1000.0;

sim::SimulatedSession soak(unsigned long seed, std::optional<std::pair<double, double>> t = {},
                           bool wander = true) {
    sim::SimulationSpec spec;
    spec.gyro_bias_wander = wander;
    spec.scenario = "thermal-soak";
    spec.sensor_profile = "raw";
    spec.rate_hz = 50.0;
    spec.seed = seed;
    spec.temperature_C = t;
    return sim::simulate(spec);
}
}  // namespace

// The worst error of the fitted curves over the calibrated range: the gyro's against its true
// bias (turn-on, the Gauss-Markov part's mean over the soak, the thermal curve), the
// accelerometer's against the curve's change from the reference.
struct CurveErrors {
    double gyro_dps = 0.0, acc_mg = 0.0;
};

CurveErrors curveErrors(const sim::SimulatedSession& sim) {
    const ThermalFit fit = fitThermal(sim.session.samples);
    const ThermalCalibration& c = fit.calibration;
    Vec3 gm_mean = Vec3::Zero();
    for (std::size_t k = 0; k < sim.session.samples.size(); ++k)
        gm_mean += (sim.session.true_gyro_bias_radps[k] -
                    sim.sensor.thermal.gyroBias(sim.session.samples[k].temp_C)) /
                   static_cast<double>(sim.session.samples.size());
    CurveErrors e;
    for (double t = c.min_C; t <= c.max_C; t += 0.5) {
        const Vec3 gyro_truth = gm_mean + sim.sensor.thermal.gyroBias(t);
        e.gyro_dps =
            std::max(e.gyro_dps, (c.gyroBias(t) - gyro_truth).cwiseAbs().maxCoeff() / kRadPerDeg);
        const Vec3 shift_truth = sim.sensor.thermal.accelerometerBias(t) -
                                 sim.sensor.thermal.accelerometerBias(c.reference_C);
        e.acc_mg =
            std::max(e.acc_mg, (c.accelerometerShift(t) - shift_truth).cwiseAbs().maxCoeff() / kMg);
    }
    std::printf("thermal curve errors: gyro %.4f deg/s, accelerometer %.3f mg\n", e.gyro_dps,
                e.acc_mg);
    return e;
}

class ThermalRecovery : public ::testing::TestWithParam<unsigned long> {};

// The targets, on a gyro whose bias does not wander: what the fit itself gets wrong.
TEST_P(ThermalRecovery, SoakGivesTheBiasCurvesWithinTheTargets) {
    const CurveErrors e = curveErrors(soak(GetParam(), {}, false));
    EXPECT_LT(e.gyro_dps, 0.01);
    EXPECT_LT(e.acc_mg, 0.5);
}

// With the raw board's Gauss-Markov wander (0.02 deg/s, 200-400 s): one soak maps time onto
// temperature, so the wander is indistinguishable from a thermal effect and the curve follows
// it (measured 0.025-0.044 deg/s on seeds 1-3; docs/calibration.md). Bounded, not the target.
TEST_P(ThermalRecovery, WanderingBiasStaysWithinItsOwnSize) {
    const CurveErrors e = curveErrors(soak(GetParam()));
    EXPECT_LT(e.gyro_dps, 0.06);
    EXPECT_LT(e.acc_mg, 0.5);
}

TEST_P(ThermalRecovery, FitsEveryAxisAboveOrderZero) {
    const auto sim = soak(GetParam());
    const ThermalCalibration c = fitThermal(sim.session.samples).calibration;
    EXPECT_NEAR(c.min_C, 5.0, 0.5);
    EXPECT_NEAR(c.max_C, 55.0, 0.5);
    for (int i = 0; i < 3; ++i) EXPECT_GE(c.gyro_radps[static_cast<std::size_t>(i)].order, 1);
}

INSTANTIATE_TEST_SUITE_P(Seeds, ThermalRecovery, ::testing::Values(1ul, 2ul, 3ul));

TEST(ThermalFit, CompensationRemovesTheDrift) {
    const auto sim = soak(4);
    CalibrationProfile profile;
    profile.thermal = fitThermal(sim.session.samples).calibration;
    const Corrector correct(profile);
    // Corrected, the still gyro reads only its Gauss-Markov wander: the first and last
    // minute's means (5 and 55 deg C) agree to the wander's size, where raw they differ by the
    // thermal curve.
    auto meanOver = [&](double from_s, double to_s, bool corrected) {
        Vec3 sum = Vec3::Zero();
        int n = 0;
        for (const ImuSample& s : sim.session.samples)
            if (s.t_s >= from_s && s.t_s < to_s) {
                sum += corrected ? correct(s).gyro_radps : s.gyro_radps;
                ++n;
            }
        return Vec3(sum / n);
    };
    const double end = sim.session.samples.back().t_s;
    const double raw_drift = (meanOver(end - 60, end, false) - meanOver(0, 60, false)).norm();
    const double left = (meanOver(end - 60, end, true) - meanOver(0, 60, true)).norm();
    EXPECT_GT(raw_drift, 0.2 * kRadPerDeg);
    EXPECT_LT(left, 0.1 * raw_drift);
    // Outside the calibrated range the correction is clamped, not extrapolated.
    ImuSample hot = sim.session.samples.back();
    hot.temp_C = 90.0;
    ImuSample edge = hot;
    edge.temp_C = profile.thermal->max_C;
    EXPECT_EQ(correct(hot).gyro_radps, correct(edge).gyro_radps);
}

TEST(ThermalFit, RefusesASpanUnderTenKelvin) {
    try {
        fitThermal(soak(1, std::pair{20.0, 27.0}).session.samples);
        FAIL() << "fitted a 7 K span";
    } catch (const CalibrationRefused& e) {
        EXPECT_NE(std::string(e.what()).find("need 10.0 K"), std::string::npos) << e.what();
    }
}

TEST(ThermalFit, RefusesASessionWithoutTemperature) {
    sim::SimulationSpec spec;
    spec.scenario = "static";
    try {
        fitThermal(sim::simulate(spec).session.samples);
        FAIL() << "fitted without temperature";
    } catch (const CalibrationRefused& e) {
        EXPECT_NE(std::string(e.what()).find("temp_C"), std::string::npos) << e.what();
    }
}

// A new power-up's gyro bias, fitted over a profile that keeps a thermal curve: the curve, not
// the bias, corrects every sample with a temperature, so before the fix the new bias was
// written and then never used (the still board read the change of turn-on bias, 0.5-1.5 deg/s
// here). Now the curve is moved to the new bias at the session's temperature and keeps its
// shape; a session without temperature cannot move it and says so.
TEST(ThermalFit, ANewPowerUpsGyroBiasMovesTheKeptCurve) {
    CalibrationProfile base;
    base.thermal = fitThermal(soak(1, std::nullopt, false).session.samples).calibration;
    sim::SimulationSpec spec;
    spec.scenario = "static";
    spec.sensor_profile = "raw";
    spec.rate_hz = 50.0;
    spec.seed = 1;  // the same board (its thermal curve is the seed's), a new power-up
    spec.gyro_turn_on_bias_dps = 1.0;
    spec.gyro_bias_wander = false;
    spec.temperature_C = std::pair{30.0, 30.0};
    const auto session = sim::simulate(spec).session;
    CalibrationRequest request;
    request.gyroscope = true;
    const CalibrationRun run = runCalibration(session.samples, request, base);
    ASSERT_TRUE(run.thermal_gyro_shift_radps);
    EXPECT_NEAR(run.thermal_anchor_C, 30.0, 1e-6);
    EXPECT_GT(run.thermal_gyro_shift_radps->norm(), 0.2 * kRadPerDeg);
    const Corrector correct(run.profile);
    Vec3 mean = Vec3::Zero();
    for (const ImuSample& s : session.samples)
        mean += correct(s).gyro_radps / static_cast<double>(session.samples.size());
    EXPECT_LT(mean.cwiseAbs().maxCoeff(), 0.01 * kRadPerDeg) << mean.transpose() / kRadPerDeg;
    // The drift with temperature is the curve's as it was.
    const ThermalCalibration& before = *base.thermal;
    const ThermalCalibration& after = *run.profile.thermal;
    EXPECT_LT(((after.gyroBias(50.0) - after.gyroBias(10.0)) -
               (before.gyroBias(50.0) - before.gyroBias(10.0)))
                  .norm(),
              1e-12);

    std::vector<ImuSample> no_temperature = session.samples;
    for (ImuSample& s : no_temperature) s.temp_C = std::nan("");
    const CalibrationRun unanchored = runCalibration(no_temperature, request, base);
    EXPECT_TRUE(unanchored.thermal_gyro_not_anchored);
    EXPECT_FALSE(unanchored.thermal_gyro_shift_radps);
    EXPECT_EQ(unanchored.profile.thermal->gyroBias(30.0), base.thermal->gyroBias(30.0));
}
