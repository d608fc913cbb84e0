// SPDX-License-Identifier: GPL-3.0-or-later
// A magnetometer whose readings come late or held, as real boards' do (docs/estimator.md,
// "The magnetometer's timing"): BROAD's lags its gyro by 11-13 ms and repeats 29 % of its
// readings at the IMU's rate.
#include <gtest/gtest.h>

#include "imuwb/attitude_ekf.h"
#include "imuwb/evaluation.h"
#include "imuwb/filter_factory.h"
#include "imuwb/sim/simulator.h"

using namespace imuwb;

namespace {

// A board wiggled by hand (up to about 400 deg/s) at 250 Hz.
Session wiggle() {
    sim::SimulationSpec spec;
    spec.scenario = "align-wiggle";
    spec.rate_hz = 250.0;
    spec.duration_s = 60.0;
    spec.seed = 21;
    return sim::simulate(spec).session;
}

// Each magnetometer reading is the one `samples` steps before (a reading that lags the gyro).
Session withLaggingMagnetometer(Session s, int samples) {
    for (std::size_t k = s.samples.size() - 1; k >= static_cast<std::size_t>(samples); --k)
        s.samples[k].mag_uT = s.samples[k - samples].mag_uT;
    return s;
}

// The magnetometer samples every `every`-th step; in between its last reading is repeated.
Session withHeldMagnetometer(Session s, int every) {
    for (std::size_t k = 0; k < s.samples.size(); ++k)
        if (k % every != 0) s.samples[k].mag_uT = s.samples[k - k % every].mag_uT;
    return s;
}

// The same with no reading in between (zero: "no reading", imu_sample.h).
Session withSlowMagnetometer(Session s, int every) {
    for (std::size_t k = 0; k < s.samples.size(); ++k)
        if (k % every != 0) s.samples[k].mag_uT.setZero();
    return s;
}

double headingRmse(const std::string& filter, const Session& s) {
    const auto f = makeFilter(filter);
    return evaluate(*f, s).heading_rmse_deg;
}

}  // namespace

// Measured before the fix: heading RMSE robust 0.119 deg on time, 0.295 deg with the field 12 ms
// late, paper 0.085 and 0.470 deg; the filters took the late field's turn for the heading's.
TEST(MagnetometerTiming, ALateFieldIsTurnedToTheGyrosTime) {
    const Session on_time = wiggle();
    const Session late = withLaggingMagnetometer(on_time, 3);  // 12 ms
    for (const char* name : {"robust", "paper"}) {
        const double reference = headingRmse(name, on_time), lagging = headingRmse(name, late);
        std::printf("%s: heading RMSE %.3f deg on time, %.3f deg 12 ms late\n", name, reference,
                    lagging);
        EXPECT_LT(lagging, 1.25 * reference + 0.05) << name;
    }
    AttitudeEkf robust(defaultEkfConfig("robust"));
    for (const ImuSample& smp : late.samples) robust.update(smp);
    EXPECT_NEAR(robust.state().mag_delay.estimate_s, 0.012, 0.002);
    // On time, the estimate stays near zero.
    robust.reset();
    for (const ImuSample& smp : on_time.samples) robust.update(smp);
    EXPECT_NEAR(robust.state().mag_delay.estimate_s, 0.0, 0.002);
}

// A magnetometer at 50 Hz on a 250 Hz stream that repeats its last reading must weigh as one
// that leaves the samples between its readings empty: a repeated reading is no new measurement
// (four of five would be, as the board turns, stale). Measured before the fix: heading RMSE
// 0.215 deg held, 0.137 deg empty between readings.
TEST(MagnetometerTiming, AHeldReadingIsNotANewOne) {
    const Session base = wiggle();
    const Session held = withHeldMagnetometer(base, 5), slow = withSlowMagnetometer(base, 5);
    const auto filter = makeFilter("robust");
    const EvaluationResult h = evaluate(*filter, held);
    const EvaluationResult z = evaluate(*filter, slow);
    std::printf("heading RMSE held %.3f, empty between readings %.3f deg\n", h.heading_rmse_deg,
                z.heading_rmse_deg);
    EXPECT_NEAR(h.heading_rmse_deg, z.heading_rmse_deg, 0.02);
    // Repeats while the board is nearly still are readings like any other (sample_gate.h).
    const std::size_t repeats = base.samples.size() - (base.samples.size() + 4) / 5;
    EXPECT_GT(h.rejections.held_mag, repeats / 2);
    EXPECT_LE(h.rejections.held_mag, repeats);
    EXPECT_EQ(h.rejections.zero_mag, 0u);
}

// "A field the disturbance gate refused is no evidence of its timing" held one reading late:
// the regression read the gate's verdict on the reading before, so the first refused reading
// of a disturbance entered the delay's sums (and its window's means) and the first good one
// after it did not.
TEST(MagnetometerTiming, ARefusedFieldIsNoEvidenceOfTheDelay) {
    const Session base = wiggle();
    AttitudeEkf robust(defaultEkfConfig("robust"));
    const AttitudeEkfState::MagnetometerDelay& d = robust.state().mag_delay;
    std::size_t k = 0;
    // Into the run, at a reading that is evidence (turning fast, the window running).
    for (; k + 2 < base.samples.size(); ++k) {
        robust.update(base.samples[k]);
        if (base.samples[k].t_s > 20.0 && d.window_started && d.readings > 100 &&
            base.samples[k + 1].gyro_radps.norm() > 2.0 && !robust.magDisturbed())
            break;
    }
    ASSERT_LT(k + 2, base.samples.size());
    const double information = d.information;
    const Vec3 mean_field = d.mean_field_uT;
    ImuSample disturbed = base.samples[k + 1];
    disturbed.mag_uT *= 2.0;  // twice the earth field's norm: refused by the gate
    robust.update(disturbed);
    ASSERT_TRUE(robust.magDisturbed());
    EXPECT_EQ(d.information, information);
    EXPECT_EQ(d.mean_field_uT, mean_field);
    // The next good reading passes the gate and is evidence again.
    const double after_refused = d.information;
    robust.update(base.samples[k + 2]);
    ASSERT_FALSE(robust.magDisturbed());
    EXPECT_GT(d.information, after_refused);
}

// A delay prior changed on a running filter (the filter panel, --set on a live board) took
// effect only at the delay's next solve, and never on a board that had not yet turned fast
// enough: the filter turned its readings by the old prior while magnetometerDelay_s() said the
// new one.
TEST(MagnetometerTiming, ANewDelayPriorTakesEffectAtOnce) {
    const Session base = wiggle();
    AttitudeEkfConfig config = defaultEkfConfig("robust");
    AttitudeEkf robust(config);
    // Still at first: no evidence of the delay yet.
    for (std::size_t k = 0; k < 50; ++k) robust.update(base.samples[k]);
    ASSERT_EQ(robust.state().mag_delay.information, 0.0);
    config.mag_delay.prior_s = 0.02;
    robust.setConfig(config);
    EXPECT_EQ(robust.state().mag_delay.estimate_s, 0.02);
    EXPECT_EQ(robust.magnetometerDelay_s(), 0.02);
    // With evidence, the estimate is solved again with the new prior at once, and what the
    // filter applies is what it reports.
    for (std::size_t k = 50; k < base.samples.size() / 2; ++k) robust.update(base.samples[k]);
    ASSERT_GT(robust.state().mag_delay.information, 0.0);
    const double before = robust.state().mag_delay.estimate_s;
    config.mag_delay.prior_s = 0.05;
    config.mag_delay.prior_sigma_s = 1e-4;  // a prior that outweighs the evidence
    robust.setConfig(config);
    EXPECT_NEAR(robust.state().mag_delay.estimate_s, 0.05, 0.005) << "was " << before;
    EXPECT_EQ(robust.magnetometerDelay_s(), robust.state().mag_delay.estimate_s);
}
