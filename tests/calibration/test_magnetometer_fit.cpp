// SPDX-License-Identifier: GPL-3.0-or-later
#include <gtest/gtest.h>

#include <chrono>

#include <numbers>
#include <random>

#include "imuwb/calib/magnetometer_fit.h"
#include "imuwb/sim/simulator.h"
#include "partial_coverage.h"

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

// A new user's walk: one reading of 2000 uT (or 3000, 1e6, 1e300) in a complete tumble was
// refused as "too little of the field's sphere: the samples cover 5.0 %", and one of 500 uT
// failed the gate ("variance 8.1 %"): the outlier set the centroid, the principal axes and
// MotionCal's variance figure by itself. A reading far off the field's sphere is dropped
// before anything else and counted.
TEST(MagnetometerFit, OneGrossOutlierDoesNotSpoilATumble) {
    const auto sim = rawSession("tumble", 2);
    const std::vector<Vec3> clean = mags(sim.session);
    const MagnetometerFit reference = fitMagnetometer(clean);
    for (const double z_uT : {500.0, 2000.0, 1e6, 1e300}) {
        std::vector<Vec3> m = clean;
        m[400].z() = z_uT;
        const MagnetometerFit fit = fitMagnetometer(m);
        EXPECT_EQ(fit.quality.samples_far_off, 1u) << z_uT;
        EXPECT_TRUE(fit.quality.passed) << z_uT << ": " << fit.quality.verdict;
        EXPECT_LT((fit.calibration.hard_iron_uT - reference.calibration.hard_iron_uT).norm(), 0.05)
            << z_uT;
        EXPECT_NEAR(fit.quality.motioncal_variance_pct, reference.quality.motioncal_variance_pct,
                    0.05)
            << z_uT;
    }
    EXPECT_EQ(reference.quality.samples_far_off, 0u);
}

// A review's case: the board lay still for 200 s before it was turned for 120 s. The median of
// the readings sat on the still pose, and the whole tumble was refused as "far off". The far-off
// test goes by the places the readings visit, not by how long they stay.
TEST(MagnetometerFit, ALongRestBeforeTheTumbleIsNotFarOff) {
    const std::vector<Vec3> tumble = mags(rawSession("tumble", 2).session);
    std::vector<Vec3> m = mags(rawSession("static", 2, 200.0).session);
    const std::size_t still = m.size();
    m.insert(m.end(), tumble.begin(), tumble.end());
    ASSERT_GT(still, tumble.size());
    const MagnetometerFit fit = fitMagnetometer(m);
    EXPECT_EQ(fit.quality.samples_far_off, 0u);
    EXPECT_LT(
        (fit.calibration.hard_iron_uT - fitMagnetometer(tumble).calibration.hard_iron_uT).norm(),
        0.5);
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
        EXPECT_NE(std::string(e.what()).find("was not turned"), std::string::npos) << e.what();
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

// Issue 13, point 3: every kind of partial data gets one refusal that names what is missing,
// never the solver's words: a 60-deg cap failed with "did not converge: Maximum number of
// iterations reached", a 45-deg cap and the first 10 s of a tumble were told "turned about one
// axis only", which is not what happened.
std::string refusalOf(const std::vector<Vec3>& m) {
    try {
        fitMagnetometer(m);
    } catch (const CalibrationRefused& e) {
        return e.what();
    }
    return {};
}

void expectCoverageRefusal(const std::string& what, bool one_axis = false) {
    EXPECT_FALSE(what.empty()) << "accepted";
    EXPECT_EQ(what.find("converge"), std::string::npos) << what;
    EXPECT_EQ(what.find("iterations"), std::string::npos) << what;
    EXPECT_EQ(what.find("one axis") != std::string::npos, one_axis) << what;
    EXPECT_NE(what.find("% of the sphere"), std::string::npos) << what;
    EXPECT_NE(what.find("no samples with the"), std::string::npos) << what;
}

TEST(MagnetometerPartialCoverage, CapsAreRefusedNamingTheMissingDirections) {
    for (unsigned long seed = 1; seed <= 4; ++seed) {
        const auto sim = rawSession("tumble", seed);
        for (const double cap_deg : {45.0, 60.0}) {
            const Vec3 centre = Vec3(0.3, -0.5, 0.8).normalized();
            SCOPED_TRACE("seed " + std::to_string(seed) + ", cap " + std::to_string(cap_deg));
            expectCoverageRefusal(refusalOf(
                partial_coverage::capOf(sim, centre, cap_deg * std::numbers::pi / 180.0)));
        }
    }
}

// The simulated tumble's first 10 s are a turn about body X with the rest still small (the
// field's cloud 1.5-3.5 uT thin and on a circle within 0.3-1.7 uT): the refusal may say so,
// and must say how much is covered and what is missing.
TEST(MagnetometerPartialCoverage, AShortTumbleIsRefusedNamingTheMissingDirections) {
    for (unsigned long seed = 1; seed <= 4; ++seed) {
        SCOPED_TRACE("seed " + std::to_string(seed));
        expectCoverageRefusal(
            refusalOf(partial_coverage::firstSecondsOf(rawSession("tumble", seed), 10.0)), true);
    }
}

// When a fit with partial coverage is accepted its sigma must be honest: the true hard-iron
// error within 3 sigma on every axis in nearly all fits (bench/magnetometer_sigma_coverage
// runs 200 fits for docs/calibration.md; this is 48 of them). The covariance alone held the
// truth in 8 % of the fits at 25-40 % coverage and in 33 % at 40-60 %.
TEST(MagnetometerPartialCoverage, SigmaIsHonestOnPartialCoverage) {
    int accepted = 0, within = 0;
    for (unsigned long seed = 1; seed <= 8; ++seed) {
        const auto sim = rawSession("tumble", seed);
        std::mt19937_64 rng(seed * 7919ULL);
        std::normal_distribution<double> normal;
        for (const double cap_deg : {70.0, 80.0, 90.0, 105.0, 120.0, 180.0}) {
            const Vec3 centre = Vec3(normal(rng), normal(rng), normal(rng)).normalized();
            try {
                const MagnetometerFit fit = fitMagnetometer(
                    partial_coverage::capOf(sim, centre, cap_deg * std::numbers::pi / 180.0));
                ++accepted;
                const Vec3 error = fit.calibration.hard_iron_uT - sim.sensor.mag.hard_iron_uT;
                within +=
                    (error.cwiseAbs().array() <= 3.0 * fit.calibration.hard_iron_sigma_uT.array())
                        .all();
            } catch (const CalibrationRefused&) {
            }
        }
    }
    ASSERT_GE(accepted, 36);
    EXPECT_GE(within, static_cast<int>(0.92 * accepted)) << within << " of " << accepted;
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
