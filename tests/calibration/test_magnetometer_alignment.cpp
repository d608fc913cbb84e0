// SPDX-License-Identifier: GPL-3.0-or-later
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "imuwb/calib/magnetometer_alignment.h"
#include "imuwb/calib/magnetometer_fit.h"
#include "imuwb/calib/profile_comparison.h"
#include "imuwb/sim/simulator.h"
#include "sensor_truth.h"

using namespace imuwb;
using namespace imuwb::calib;
using imuwb::sensor_truth::trueAccelerometer;

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

sim::SimulatedSession rawSession(const std::string& scenario, unsigned long seed) {
    sim::SimulationSpec spec;
    spec.scenario = scenario;
    spec.sensor_profile = "raw";
    spec.seed = seed;
    return sim::simulate(spec);
}

MagnetometerCalibration trueMagnetometer(const sim::SensorModel& m) {
    MagnetometerCalibration c;
    c.hard_iron_uT = m.mag.hard_iron_uT;
    c.soft_iron = m.mag.soft_iron;
    c.alignment_rad = m.mag.alignment_rad;
    c.field_norm_uT = m.earth_field_ned_uT.norm();
    return c;
}

}  // namespace

class MagnetometerAlignmentRecovery : public ::testing::TestWithParam<unsigned long> {};

// The target: heading error of the calibrated magnetometer below 0.5 deg RMS at tilts
// up to 60 deg, on a tumble.
TEST_P(MagnetometerAlignmentRecovery, TumbleGivesHeadingWithinHalfADegree) {
    const auto sim = rawSession("tumble", GetParam());
    std::vector<Vec3> mag;
    for (const ImuSample& s : sim.session.samples) mag.push_back(s.mag_uT);
    const MagnetometerFit iron = fitMagnetometer(mag);
    const MagnetometerAlignmentFit fit = fitMagnetometerAlignment(
        sim.session.samples, iron.calibration, trueAccelerometer(sim.sensor));
    const Vec3& truth = sim.sensor.mag.alignment_rad;
    ASSERT_GT(truth.norm(), 0.5 * kDeg);  // the raw board has a rotation worth finding
    EXPECT_LT((fit.alignment_rad - truth).norm(), 0.1 * kDeg);
    EXPECT_NEAR(fit.quality.dip_deg, 60.0, 0.1);
    EXPECT_LT(fit.quality.residual_rms_deg, fit.quality.residual_unaligned_rms_deg);
    for (int i = 0; i < 3; ++i) EXPECT_GT(fit.alignment_sigma_rad(i), 0.0);

    MagnetometerCalibration fitted = iron.calibration;
    const HeadingError without = magnetometerHeadingError(fitted, trueMagnetometer(sim.sensor));
    fitted.alignment_rad = fit.alignment_rad;
    const HeadingError with = magnetometerHeadingError(fitted, trueMagnetometer(sim.sensor));
    EXPECT_LT(with.rms_rad, 0.5 * kDeg);
    EXPECT_GT(without.rms_rad, with.rms_rad);
}

INSTANTIATE_TEST_SUITE_P(Seeds, MagnetometerAlignmentRecovery,
                         ::testing::Values(1ul, 2ul, 3ul, 4ul));

// A review of the sigmas (bench/calibration_sigma_coverage.cpp): over 30 tumbles, with the true
// hard and soft iron and accelerometer given, the alignment's error was 1.45 sigma RMS, and on
// the x axis 1.3 sigma on average (a bias: the first samples kept in each cell pair had their
// noise along the turn). An honest sigma and an unbiased fit give an RMS near 1 and a mean z
// near 0 (its spread over 30 seeds is 0.18).
TEST(MagnetometerAlignmentSigma, ErrorsOverManyTumblesAreAsLargeAsTheSigmasSay) {
    constexpr int kSeeds = 30;
    Vec3 sum_z = Vec3::Zero(), sum_z2 = Vec3::Zero();
    for (int seed = 1; seed <= kSeeds; ++seed) {
        const auto sim = rawSession("tumble", static_cast<unsigned long>(seed));
        const MagnetometerAlignmentFit fit = fitMagnetometerAlignment(
            sim.session.samples, trueMagnetometer(sim.sensor), trueAccelerometer(sim.sensor));
        const Vec3 z = (fit.alignment_rad - sim.sensor.mag.alignment_rad)
                           .cwiseQuotient(fit.alignment_sigma_rad);
        sum_z += z;
        sum_z2 += z.cwiseAbs2();
    }
    const double rms = std::sqrt(sum_z2.sum() / (3.0 * kSeeds));
    EXPECT_GT(rms, 0.7);
    EXPECT_LT(rms, 1.2);
    for (int i = 0; i < 3; ++i) EXPECT_LT(std::abs(sum_z(i) / kSeeds), 0.8) << "axis " << i;
}

TEST(MagnetometerAlignmentRefusal, StaticBoardHasNoVarietyOfAttitude) {
    const auto sim = rawSession("static", 1);
    MagnetometerCalibration iron = trueMagnetometer(sim.sensor);
    iron.alignment_rad.setZero();
    EXPECT_THROW(fitMagnetometerAlignment(sim.session.samples, iron, trueAccelerometer(sim.sensor)),
                 CalibrationRefused);
}

TEST(HeadingError, IdenticalProfilesHaveNone) {
    MagnetometerCalibration c;
    c.hard_iron_uT = Vec3(10, -20, 30);
    c.field_norm_uT = 50.0;
    const HeadingError e = magnetometerHeadingError(c, c);
    EXPECT_LT(e.max_rad, 1e-9);
    EXPECT_GT(e.attitudes, 1000u);
}

TEST(HeadingError, ARotationAboutBodyZShowsAsHeadingOnALevelBoard) {
    MagnetometerCalibration truth, fitted;
    truth.field_norm_uT = fitted.field_norm_uT = 50.0;
    fitted.alignment_rad = Vec3(0.0, 0.0, 1.0 * kDeg);
    HeadingCheckOptions level;
    level.max_tilt_rad = 0.0;
    const HeadingError e = magnetometerHeadingError(fitted, truth, level);
    EXPECT_NEAR(e.rms_rad, 1.0 * kDeg, 1e-9);
    EXPECT_NEAR(e.max_rad, 1.0 * kDeg, 1e-9);
}
