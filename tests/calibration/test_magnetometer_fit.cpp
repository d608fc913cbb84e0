// SPDX-License-Identifier: GPL-3.0-or-later
#include <gtest/gtest.h>

#include <chrono>

#include "imuwb/calib/magnetometer_fit.h"
#include "imuwb/sim/simulator.h"

using namespace imuwb;
using namespace imuwb::calib;

namespace {

sim::SimulatedSession rawSession(const std::string& scenario, unsigned long seed,
                                 double duration = 0.0) {
    sim::SimulationSpec spec;
    spec.scenario = scenario;
    spec.sensor_profile = "raw";
    spec.seed = seed;
    spec.duration_s = duration;
    return sim::simulate(spec);
}

std::vector<Vec3> mags(const Session& s) {
    std::vector<Vec3> m;
    for (const auto& x : s.samples) m.push_back(x.mag_uT);
    return m;
}

Eigen::Matrix3d unitDeterminant(const Eigen::Matrix3d& w) { return w / std::cbrt(w.determinant()); }

}  // namespace

class MagnetometerRecovery : public ::testing::TestWithParam<unsigned long> {};

TEST_P(MagnetometerRecovery, RecoversHardAndSoftIronOfASimulatedTumble) {
    const auto sim = rawSession("tumble", GetParam());
    const MagnetometerFit fit = fitMagnetometer(mags(sim.session));
    const double field = sim.sensor.earth_field_ned_uT.norm();
    // The truth's W maps to the true 50 uT; the fit's has det 1: compare at det 1, the hard
    // iron in percent of the field.
    const Vec3 hard_err = fit.calibration.hard_iron_uT - sim.sensor.mag.hard_iron_uT;
    EXPECT_LT(hard_err.norm() / field, 0.003)
        << "hard iron error " << hard_err.transpose() << " uT";
    const Eigen::Matrix3d w_true = unitDeterminant(sim.sensor.mag.soft_iron);
    EXPECT_LT((fit.calibration.soft_iron - w_true).cwiseAbs().maxCoeff(), 0.003);
    EXPECT_LT(fit.quality.residual_rms_pct, 1.0);
    EXPECT_LT(fit.quality.holdout_rms_pct, 1.0);
    EXPECT_TRUE(fit.quality.passed) << fit.quality.verdict;
    EXPECT_GT(fit.quality.coverage_percent, 80.0);
    // The 1-deg thinning fits enough samples for a hard iron known to 0.05 % of the field
    // (6-deg cells, as ArduPilot, gave 0.06-0.09 %).
    EXPECT_LT(100.0 * fit.calibration.hard_iron_sigma_uT.maxCoeff() / field, 0.05);
    // The reported sigmas are of the right size: the errors lie within 5 sigma.
    for (int i = 0; i < 3; ++i) {
        EXPECT_GT(fit.calibration.hard_iron_sigma_uT(i), 0.0);
        EXPECT_LT(std::abs(hard_err(i)), 5.0 * fit.calibration.hard_iron_sigma_uT(i) + 0.02);
    }
}

INSTANTIATE_TEST_SUITE_P(Seeds, MagnetometerRecovery, ::testing::Values(1ul, 2ul, 3ul, 4ul));

// One sample in a hundred is a spike of 20-60 uT (a motor starting, a screwdriver nearby): the
// fit drops them and still meets the targets.
TEST(MagnetometerFit, DropsSpikesAndStillMeetsTheTargets) {
    const auto sim = rawSession("tumble", 2);
    std::vector<Vec3> m = mags(sim.session);
    for (std::size_t i = 50; i < m.size(); i += 100)
        m[i] += Vec3(20.0 + static_cast<double>(i % 41), -15.0, 10.0);
    const MagnetometerFit fit = fitMagnetometer(m);
    EXPECT_GT(fit.quality.samples_rejected, 10u);
    const double field = sim.sensor.earth_field_ned_uT.norm();
    EXPECT_LT((fit.calibration.hard_iron_uT - sim.sensor.mag.hard_iron_uT).norm() / field, 0.003);
    EXPECT_LT((fit.calibration.soft_iron - unitDeterminant(sim.sensor.mag.soft_iron))
                  .cwiseAbs()
                  .maxCoeff(),
              0.003);
    EXPECT_LT(fit.quality.holdout_rms_pct, 1.0);
    // A clean tumble loses nothing to the rejection.
    EXPECT_EQ(fitMagnetometer(mags(sim.session)).quality.samples_rejected, 0u);
}

TEST(MagnetometerFit, RefusesNaN) {
    auto m = mags(rawSession("tumble", 1).session);
    m[17].y() = std::numeric_limits<double>::quiet_NaN();
    try {
        fitMagnetometer(m);
        FAIL() << "accepted NaN";
    } catch (const CalibrationRefused& e) {
        EXPECT_NE(std::string(e.what()).find("sample 17 is not finite"), std::string::npos);
    }
}

TEST(MagnetometerFit, RefusesTooFewSamples) {
    auto m = mags(rawSession("tumble", 1).session);
    m.resize(40);
    EXPECT_THROW(fitMagnetometer(m), CalibrationRefused);
}

TEST(MagnetometerFit, RefusesAStaticBoardSayingWhatIsMissing) {
    try {
        fitMagnetometer(mags(rawSession("static", 1, 20.0).session));
        FAIL() << "fitted a static board";
    } catch (const CalibrationRefused& e) {
        EXPECT_NE(std::string(e.what()).find("or not at all"), std::string::npos) << e.what();
    }
}

TEST(MagnetometerFit, RefusesRotationAboutOneAxis) {
    // Turning on a table (yaw only): the field sweeps a circle, a flat cloud.
    std::vector<Vec3> m;
    const Vec3 field(20.0, 0.0, 46.0);
    for (int i = 0; i < 2000; ++i) {
        const double yaw = i * 0.01;
        m.push_back(Quat(Eigen::AngleAxisd(yaw, Vec3::UnitZ())).conjugate() * field +
                    Vec3(10, -5, 3));
    }
    try {
        fitMagnetometer(m);
        FAIL() << "fitted a yaw-only rotation";
    } catch (const CalibrationRefused& e) {
        EXPECT_NE(std::string(e.what()).find("one axis only"), std::string::npos) << e.what();
    }
}

TEST(MagnetometerFit, RefusesHalfASphereNamingTheMissingAxes) {
    // Only orientations with the field in a band just above the body's XY plane: neither +Z
    // nor -Z ever points along the field.
    std::vector<Vec3> m;
    for (int i = 0; i < 3000; ++i) {
        const double z = -0.4 * (i + 0.5) / 3000.0, r = std::sqrt(1.0 - z * z);
        const double phi = i * 2.399963229728653;
        m.push_back(50.0 * Vec3(r * std::cos(phi), r * std::sin(phi), z) + Vec3(10, -5, 3));
    }
    try {
        fitMagnetometer(m);
        FAIL() << "fitted a partial sphere";
    } catch (const CalibrationRefused& e) {
        const std::string what = e.what();
        EXPECT_NE(what.find("no samples with the +Z axis pointing along the earth's field"),
                  std::string::npos)
            << what;
        EXPECT_NE(what.find("no samples with the -Z axis pointing along the earth's field"),
                  std::string::npos)
            << what;
    }
}

TEST(MagnetometerFit, RefusesAFieldThatIsNotTheEarths) {
    auto m = mags(rawSession("tumble", 2).session);
    for (Vec3& v : m) v *= 10.0;  // mgauss read as uT
    try {
        fitMagnetometer(m);
        FAIL() << "accepted a 500 uT field";
    } catch (const CalibrationRefused& e) {
        EXPECT_NE(std::string(e.what()).find("outside 15"), std::string::npos) << e.what();
    }
}

TEST(SphereCoverage, EqualAreaCellsAreHitEvenlyByUniformDirections) {
    std::vector<Vec3> d;
    for (int i = 0; i < 20000; ++i) {
        // Fibonacci sphere: near-uniform directions.
        const double z = 1.0 - 2.0 * (i + 0.5) / 20000.0, r = std::sqrt(1.0 - z * z);
        const double phi = i * 2.399963229728653;
        d.emplace_back(r * std::cos(phi), r * std::sin(phi), z);
    }
    const SphereCoverage c = sphereCoverage(d);
    EXPECT_EQ(c.cellsHit(), 100);
    EXPECT_DOUBLE_EQ(c.motionCalGaps(), 0.0);
    for (int n : c.counts) EXPECT_NEAR(n, 200, 20);
    EXPECT_TRUE(c.missingAxes("gravity").empty());
}
