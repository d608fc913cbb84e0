// SPDX-License-Identifier: GPL-3.0-or-later
// A gyro whose scale is off, as an uncalibrated consumer gyro's is by 1-3 % (attitude_ekf.h,
// GyroScale; docs/estimator.md, "The gyro's scale"). On real data: test_broad_dataset.
#include <gtest/gtest.h>

#include <cstdio>
#include <optional>
#include <random>

#include "imuwb/attitude_ekf.h"
#include "imuwb/evaluation.h"
#include "imuwb/filter_factory.h"
#include "imuwb/sim/simulator.h"

using namespace imuwb;

namespace {

// A board tumbled about all axes at 250 Hz, calibrated sensors.
Session tumble(unsigned long seed) {
    sim::SimulationSpec spec;
    spec.scenario = "tumble";
    spec.rate_hz = 250.0;
    spec.duration_s = 120.0;
    spec.seed = seed;
    return sim::simulate(spec).session;
}

// Each gyro axis reads `reading_over_true` times the rate it measured (bias included).
Session withGyroScale(Session s, const Vec3& reading_over_true) {
    for (ImuSample& smp : s.samples)
        smp.gyro_radps = smp.gyro_radps.cwiseProduct(reading_over_true);
    return s;
}

struct FilterRun {
    EvaluationResult result;
    std::optional<Vec3> scale_correction;
};

FilterRun runRobust(const Session& s, bool estimate_scale = true) {
    AttitudeEkfConfig config = defaultEkfConfig("robust");
    config.gyro_scale.estimate = estimate_scale;
    AttitudeEkf robust(config);
    FilterRun run;
    run.result = evaluate(robust, s);
    run.scale_correction = robust.gyroScaleCorrection();
    return run;
}

}  // namespace

// A gyro 2 % slow on x and 2 % fast on z in a tumble: the correction moves towards the truth on
// the axis the board turns most about, and the attitude is better for it. The prior (3 %, one
// reading's worth per window) lets it learn slowly on a simulated field: in two minutes a
// quarter of x's error, and nothing of z's, about which the tumble turns little (a magnetometer
// the filter cannot tell from a poorly calibrated one, docs/estimator.md). Measured (seeds 21, 22):
// inclination RMSE 0.33 / 0.21 deg true gyro, 1.76 / 1.64 deg scaled without the estimate, 1.50
// / 1.44 with it; x's correction +0.53 / +0.38 % of +2.04 %.
TEST(GyroScale, AScaleErrorIsLearnedWhereTheBoardTurns) {
    const Vec3 reading_over_true(0.98, 1.0, 1.02);
    const double true_x = 1.0 / reading_over_true.x() - 1.0;
    for (const unsigned long seed : {21ul, 22ul}) {
        const Session scaled = withGyroScale(tumble(seed), reading_over_true);
        const FilterRun without = runRobust(scaled, false), with = runRobust(scaled);
        ASSERT_TRUE(with.scale_correction.has_value());
        const Vec3 k = *with.scale_correction;
        std::printf(
            "seed %lu: inclination RMSE %.3f deg without the estimate, %.3f with; "
            "heading %.3f / %.3f deg; correction %+.3f %+.3f %+.3f %%\n",
            seed, without.result.inclination_rmse_deg, with.result.inclination_rmse_deg,
            without.result.heading_rmse_deg, with.result.heading_rmse_deg, 1e2 * k.x(), 1e2 * k.y(),
            1e2 * k.z());
        EXPECT_LT(with.result.inclination_rmse_deg, 0.92 * without.result.inclination_rmse_deg)
            << "seed " << seed;
        EXPECT_LT(with.result.heading_rmse_deg, 0.9 * without.result.heading_rmse_deg)
            << "seed " << seed;
        EXPECT_GT(k.x(), 0.15 * true_x) << "seed " << seed;
        EXPECT_LT(k.x(), true_x) << "seed " << seed;
        // The axis that has no error gets none.
        EXPECT_NEAR(k.y(), 0.0, 0.002) << "seed " << seed;
    }
}

// A true gyro is left as it is: the correction stays within 0.1 % (measured: 0.04 % at most).
TEST(GyroScale, ATrueGyroIsLeftAsItIs) {
    for (const unsigned long seed : {21ul, 22ul}) {
        const FilterRun run = runRobust(tumble(seed));
        ASSERT_TRUE(run.scale_correction.has_value());
        for (int axis = 0; axis < 3; ++axis)
            EXPECT_NEAR((*run.scale_correction)[axis], 0.0, 0.001)
                << "seed " << seed << " axis " << axis;
    }
}

// The correction is reported only by a filter that estimates it: the paper's EKF has the bias
// alone in its model.
TEST(GyroScale, OnlyAFilterThatEstimatesItReportsIt) {
    EXPECT_TRUE(makeFilter("robust")->gyroScaleCorrection().has_value());
    EXPECT_FALSE(makeFilter("paper")->gyroScaleCorrection().has_value());
    EXPECT_FALSE(makeFilter("gyro")->gyroScaleCorrection().has_value());
}

// A new prior takes effect at once (the filter panel edits parameters while the filter runs),
// as the magnetometer delay's does: a prior of almost no spread pulls a learned correction back
// to zero at the next sample.
TEST(GyroScale, ANewPriorTakesEffectAtOnce) {
    const Session scaled = withGyroScale(tumble(21), Vec3(0.98, 1.0, 1.02));
    AttitudeEkfConfig config = defaultEkfConfig("robust");
    AttitudeEkf robust(config);
    for (const ImuSample& smp : scaled.samples) robust.update(smp);
    ASSERT_GT(robust.gyroScaleCorrection()->cwiseAbs().maxCoeff(), 0.003);
    config.gyro_scale.prior_sigma = 1e-4;
    robust.setConfig(config);
    EXPECT_LT(robust.gyroScaleCorrection()->cwiseAbs().maxCoeff(), 0.0003);
}

// A knocked or vibrating board's readings are no evidence (GyroScale::max_vibration_mps2): with
// every sample shaken at 2 m/s^2 (white, per axis) the correction stays at its prior, also when
// the vibration does not weigh the accelerometer (`vibration_noise` off: the measure was not
// taken then, and every reading counted as steady).
TEST(GyroScale, AVibratingBoardTeachesNoScale) {
    Session shaken = withGyroScale(tumble(21), Vec3(0.98, 1.0, 1.02));
    std::mt19937 rng(5);
    std::normal_distribution<double> vibration(0.0, 2.0);
    for (ImuSample& smp : shaken.samples)
        smp.acc_mps2 += Vec3(vibration(rng), vibration(rng), vibration(rng));
    for (const bool vibration_noise : {true, false}) {
        AttitudeEkfConfig config = defaultEkfConfig("robust");
        config.trust.vibration_noise = vibration_noise;
        AttitudeEkf robust(config);
        for (const ImuSample& smp : shaken.samples) robust.update(smp);
        EXPECT_EQ(robust.state().gyro_scale.information, Eigen::Matrix3d::Zero())
            << "vibration_noise " << vibration_noise;
        EXPECT_EQ(*robust.gyroScaleCorrection(), Vec3::Zero())
            << "vibration_noise " << vibration_noise;
        EXPECT_GT(robust.state().mag_delay.readings, 1000);  // the delay still learns
    }
}

// A prior of no spread, which the parameter table refuses but the API can be given, leaves the
// correction at zero instead of making every rate NaN (the solve's system is then singular).
TEST(GyroScale, APriorOfNoSpreadLeavesTheGyroAsItIs) {
    AttitudeEkfConfig config = defaultEkfConfig("robust");
    config.gyro_scale.prior_sigma = 0.0;
    AttitudeEkf robust(config);
    const Session s = tumble(21);
    for (std::size_t k = 0; k < 500; ++k) robust.update(s.samples[k]);
    EXPECT_TRUE(robust.gyroScaleCorrection()->allFinite());
    EXPECT_TRUE(robust.attitude().coeffs().allFinite());
    EXPECT_EQ(robust.rejections().numeric_faults, 0u);
}
