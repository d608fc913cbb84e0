// SPDX-License-Identifier: GPL-3.0-or-later
// The calibration wizard's steps on the simulated board's workbench-demo scenario (an
// uncalibrated "raw" sensor): fed in live-sized batches, each step must finish where its part
// of the scenario is, and the profile must land within the calibration issue's tolerances of
// the simulator's truth.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>

#include "imuwb/calib/profile_comparison.h"
#include "imuwb/io/truth_json.h"
#include "imuwb/sim/simulator.h"
#include "imuwb/sim/trajectory.h"
#include "imuwb/wizard/wizard_result.h"
#include "wizard_demo.h"

using namespace imuwb;

namespace {

const wizard_demo::WorkbenchDemoParts kParts = wizard_demo::workbenchDemoParts();
const double kTumbleEnd = kParts.tumble_end_s, kPosesBegin = kParts.poses_begin_s;
const double kPosesEnd = kParts.poses_end_s, kStillBegin = kParts.still_begin_s;
const double kStillEnd = kParts.still_end_s;

struct Demo {
    sim::SimulationSpec spec;
    sim::SimulatedSession sim;
    // The raw board at 200 Hz, with `adjust` changing the spec (a seed, a gyro bias).
    explicit Demo(const std::function<void(sim::SimulationSpec&)>& adjust = {}) {
        spec.scenario = "workbench-demo";
        spec.sensor_profile = "raw";
        spec.rate_hz = 200.0;
        if (adjust) adjust(spec);
        sim = sim::simulate(spec);
    }
    // In batches of 10: one serial read at 200 Hz.
    template <class Step, class Stop>
    double feed(Step& step, double begin, double end, Stop stop) const {
        return wizard_demo::feedInBatches(sim.session, step, begin, end, 10, stop);
    }
};

const Demo& demo() {
    static const Demo d;
    return d;
}

// The magnetometer, accelerometer and gyro steps fed the demo's parts in order, the gyro's still
// recording 40 s.
struct ThreeSteps {
    wizard::MagnetometerStep mag;
    wizard::AccelerometerStep acc;
    wizard::GyroscopeStep gyro;
    ThreeSteps() {
        demo().feed(mag, 0.0, kTumbleEnd, [&] { return mag.done(); });
        demo().feed(acc, kPosesBegin, kPosesEnd, [] { return false; });
        gyro.start(40.0);
        demo().feed(gyro, kStillBegin, kStillEnd, [&] { return gyro.readyToFit(); });
        gyro.finish();
    }
};

}  // namespace

TEST(WizardSteps, MagnetometerStepFinishesDuringTheTumble) {
    wizard::MagnetometerStep mag;
    EXPECT_FALSE(mag.hints().empty());
    const double t = demo().feed(mag, 0.0, kTumbleEnd, [&] { return mag.done(); });
    EXPECT_TRUE(mag.done()) << "coverage " << mag.coverage().cellsHit() << " %, "
                            << (mag.fit() ? mag.fit()->quality.verdict : mag.refusal());
    EXPECT_LT(t, kTumbleEnd);
    EXPECT_GE(mag.progress(), 1.0);
    // Thinned: far fewer than the 200 Hz samples, but enough for the fit.
    EXPECT_LT(mag.samples().size(), static_cast<std::size_t>(t * 200.0));
    EXPECT_GT(mag.samples().size(), 300u);
    // A passing fit puts the corrected points on the unit sphere.
    double worst = 0.0;
    for (const Vec3& p : mag.correctedPoints()) worst = std::max(worst, std::abs(p.norm() - 1.0));
    EXPECT_LT(worst, 0.05);
    EXPECT_EQ(mag.hints().size(), 1u);
    ASSERT_TRUE(mag.hardIronSigmaPercent().has_value());
    EXPECT_LE(*mag.hardIronSigmaPercent(), mag.options().hard_iron_sigma_goal_pct);
}

// Fixed bug: a flight log's magnetometer is slower than its IMU, and its session holds a reading
// on the first sample at or after it, zero between (imu_sample.h). The step kept the zeros as
// readings, one in every few, and never finished on a replayed ArduPilot log (10 Hz MAG).
TEST(WizardSteps, MagnetometerStepSkipsTheSamplesBetweenReadings) {
    Session slow = demo().sim.session;
    for (std::size_t k = 0; k < slow.samples.size(); ++k)
        if (k % 20 != 0) slow.samples[k].mag_uT = Vec3::Zero();
    wizard::MagnetometerStep mag;
    wizard_demo::feedInBatches(slow, mag, 0.0, kTumbleEnd, 10, [&] { return mag.done(); });
    for (const ImuSample& s : mag.samples()) ASSERT_TRUE(s.hasMagnetometerReading()) << s.t_s;
    EXPECT_TRUE(mag.done()) << (mag.fit() ? mag.fit()->quality.verdict : mag.refusal());
    double worst = 0.0;
    for (const Vec3& p : mag.correctedPoints()) worst = std::max(worst, std::abs(p.norm() - 1.0));
    EXPECT_LT(worst, 0.05);
    // A board without a magnetometer: nothing is kept, and the step says why.
    wizard::MagnetometerStep none;
    std::vector<ImuSample> zeros(50);
    for (std::size_t k = 0; k < zeros.size(); ++k) zeros[k].t_s = 0.1 * static_cast<double>(k);
    none.add(zeros);
    EXPECT_TRUE(none.samples().empty());
    ASSERT_EQ(none.hints().size(), 1u);
    EXPECT_NE(none.hints()[0].find("no magnetometer readings: 50 samples"), std::string::npos)
        << none.hints()[0];
}

// Fixed bug: the step kept a sample when the field had moved 0.8 uT from the last one kept,
// which, while the board rests, keeps the samples with the largest noise (the kept samples'
// spread was well above the sensor's). Decimation in time keeps the noise what it is.
TEST(WizardSteps, MagnetometerStepKeepsTheNoiseOfARestingBoard) {
    wizard::MagnetometerStep mag;
    std::vector<ImuSample> stream;
    for (const ImuSample& s : demo().sim.session.samples)
        if (s.t_s >= kStillBegin + 2.0 && s.t_s < kStillEnd - 2.0) stream.push_back(s);
    ASSERT_GT(stream.size(), 5000u);
    auto spread = [](const std::vector<ImuSample>& samples) {
        Vec3 mean = Vec3::Zero();
        for (const ImuSample& s : samples) mean += s.mag_uT;
        mean /= static_cast<double>(samples.size());
        double sum = 0.0;
        for (const ImuSample& s : samples) sum += (s.mag_uT - mean).squaredNorm();
        return std::sqrt(sum / static_cast<double>(samples.size()));
    };
    for (std::size_t i = 0; i < stream.size(); i += 10)
        mag.add({stream.begin() + static_cast<std::ptrdiff_t>(i),
                 stream.begin() + static_cast<std::ptrdiff_t>(std::min(i + 10, stream.size()))});
    ASSERT_GT(mag.samples().size(), 1000u);
    EXPECT_NEAR(spread(mag.samples()) / spread(stream), 1.0, 0.1);
}

// The step ends only on a precise fit: with an unreachable precision goal it keeps asking
// for more turning, and says how precise the fit is.
TEST(WizardSteps, MagnetometerStepWaitsForAPreciseFit) {
    wizard::MagnetometerStepOptions strict;
    strict.hard_iron_sigma_goal_pct = 1e-4;
    wizard::MagnetometerStep mag(strict);
    demo().feed(mag, 0.0, kTumbleEnd, [] { return false; });
    ASSERT_TRUE(mag.fit() && mag.fit()->quality.passed);
    EXPECT_GE(mag.progress(), 1.0);
    EXPECT_FALSE(mag.precise());
    EXPECT_FALSE(mag.done());
    bool says_precision = false;
    for (const std::string& h : mag.hints())
        says_precision =
            says_precision || h.find("refine the fit: hard iron +/- 0.0") != std::string::npos;
    EXPECT_TRUE(says_precision);
}

TEST(WizardSteps, MagnetometerStepNamesWhatIsMissingAfterOneOrientation) {
    wizard::MagnetometerStep mag;
    demo().feed(mag, 0.0, 2.0, [] { return false; });  // the still start: one direction only
    EXPECT_FALSE(mag.done());
    EXPECT_FALSE(mag.fit().has_value());
    bool names_an_axis = false;
    for (const std::string& h : mag.hints())
        names_an_axis = names_an_axis || h.find("axis pointing along") != std::string::npos;
    EXPECT_TRUE(names_an_axis);
}

TEST(WizardSteps, AccelerometerStepTakesEveryPoseWithCountdown) {
    wizard::AccelerometerStep acc;
    bool counted_down = false;
    demo().feed(acc, kPosesBegin, kPosesEnd, [&] {
        if (const auto c = acc.countdownSeconds(); c && *c > 0.0 && *c < 3.0) counted_down = true;
        return false;
    });
    EXPECT_TRUE(counted_down);
    EXPECT_TRUE(acc.done()) << acc.poses().size() << " poses";
    for (const bool f : acc.facesDone()) EXPECT_TRUE(f);
    EXPECT_GE(acc.tiltedPoses(), 6u);
    ASSERT_TRUE(acc.fit().has_value());
    for (const auto& p : acc.poses()) EXPECT_LT(std::abs(p.residual_mg), 2.0);
}

// Fixed: the step's still detection ran over every sample four times a second of data, so on
// a 1 kHz board it soon took longer than the GUI thread may be blocked. It now sees at most
// 200 samples per second; the fit at the end still takes every sample.
TEST(WizardSteps, AccelerometerStepOnA1kHzBoardDetectsOn200Hz) {
    sim::SimulationSpec spec;
    spec.scenario = "six-pose";
    spec.sensor_profile = "raw";
    spec.rate_hz = 1000.0;
    const sim::SimulatedSession board = sim::simulate(spec);
    wizard::AccelerometerStep acc;
    const auto& samples = board.session.samples;
    for (std::size_t i = 0; i < samples.size(); i += 50)
        acc.add({samples.begin() + static_cast<std::ptrdiff_t>(i),
                 samples.begin() + static_cast<std::ptrdiff_t>(std::min(i + 50, samples.size()))});
    EXPECT_EQ(acc.samples().size(), samples.size());
    EXPECT_NEAR(static_cast<double>(acc.detectionSamples().size()),
                static_cast<double>(samples.size()) / 5.0, 2.0);
    EXPECT_TRUE(acc.done()) << acc.poses().size() << " poses";
    const wizard::MagnetometerStep mag;
    const wizard::GyroscopeStep gyro;
    const wizard::WizardResult r = wizard::finishCalibration(mag, acc, gyro, {}, "1 kHz board");
    const calib::ProfileComparison c =
        calib::compareProfiles(r.profile, io::truthProfile(spec, board.sensor, board.session));
    EXPECT_LT(c.accel_bias_max_err_mg.value(), 1.0);
    EXPECT_LT(c.accel_scale_max_err_pct.value(), 0.05);
    EXPECT_LT(c.accel_misalignment_max_err_deg.value(), 0.05);
}

TEST(WizardSteps, AccelerometerStepCountsARepeatedOrientationOnce) {
    wizard::AccelerometerStep acc;
    // The first pose (level) for 4 s, then the same data again later in time.
    std::vector<ImuSample> first;
    for (const ImuSample& s : demo().sim.session.samples)
        if (s.t_s >= kPosesBegin && s.t_s < kPosesBegin + 4.0) first.push_back(s);
    acc.add(first);
    for (ImuSample& s : first) s.t_s += 10.0;
    acc.add(first);
    EXPECT_EQ(acc.poses().size(), 1u);
    EXPECT_FALSE(acc.countdownSeconds().has_value());  // already taken
}

TEST(WizardSteps, GyroStepRestartsWhenTheBoardMovesAndFitsTheStill) {
    wizard::GyroscopeStep gyro;
    gyro.start(30.0);
    // Started during the turn into the still minute: the turn restarts it.
    demo().feed(gyro, kPosesEnd - 1.0, kStillEnd, [&] { return gyro.readyToFit(); });
    EXPECT_FALSE(gyro.recording());
    EXPECT_FALSE(gyro.done());
    gyro.finish();
    EXPECT_GE(gyro.restarts(), 1);
    EXPECT_NE(gyro.lastRestartReason().find("turned"), std::string::npos);
    ASSERT_TRUE(gyro.done()) << gyro.refusal();
    EXPECT_NEAR(gyro.recordedSeconds(), 30.0, 0.1);
    for (const auto& axis : gyro.allan()) EXPECT_GE(axis.size(), 8u);
    ASSERT_TRUE(gyro.fit()->noise.has_value());
    const Vec3 true_bias = demo().sim.session.true_gyro_bias_radps[static_cast<std::size_t>(
        (kStillBegin + 15.0) * 200.0)];
    // The raw sensor's gyro also has scale errors, but still its reading is the bias.
    EXPECT_LT((gyro.fit()->calibration.bias_radps - true_bias).cwiseAbs().maxCoeff(), 2e-3);
}

TEST(WizardSteps, SamplesPlayedAgainAreTakenOnce) {
    std::vector<ImuSample> part;
    for (const ImuSample& s : demo().sim.session.samples)
        if (s.t_s >= 10.0 && s.t_s < 20.0) part.push_back(s);
    wizard::MagnetometerStep mag;
    wizard::AccelerometerStep acc;
    wizard::GyroscopeStep gyro;
    gyro.start(100.0);
    for (int pass = 0; pass < 2; ++pass) {  // a replay seeked back and played again
        mag.add(part);
        acc.add(part);
    }
    EXPECT_EQ(acc.samples().size(), part.size());
    const std::size_t kept = mag.samples().size();
    mag.add(part);
    EXPECT_EQ(mag.samples().size(), kept);
    std::vector<ImuSample> still;
    for (const ImuSample& s : demo().sim.session.samples)
        if (s.t_s >= kStillBegin && s.t_s < kStillBegin + 5.0) still.push_back(s);
    gyro.add(still);
    gyro.add(still);
    EXPECT_EQ(gyro.samples().size(), still.size());
}

TEST(WizardSteps, StepsSkipNonFiniteSamples) {
    ImuSample bad;
    bad.t_s = 1.0;
    bad.mag_uT = Vec3::Constant(std::numeric_limits<double>::quiet_NaN());
    bad.acc_mps2 = bad.mag_uT;
    bad.gyro_radps = bad.mag_uT;
    wizard::MagnetometerStep mag;
    wizard::AccelerometerStep acc;
    wizard::GyroscopeStep gyro;
    gyro.start(10.0);
    mag.add({bad});
    acc.add({bad});
    gyro.add({bad});
    EXPECT_TRUE(mag.samples().empty());
    EXPECT_TRUE(acc.samples().empty());
    EXPECT_TRUE(gyro.samples().empty());
}

TEST(WizardSteps, NothingToFitIsRefused) {
    const wizard::MagnetometerStep mag;
    const wizard::AccelerometerStep acc;
    const wizard::GyroscopeStep gyro;
    EXPECT_THROW(wizard::finishCalibration(mag, acc, gyro, {}, "board"), calib::CalibrationRefused);
}

TEST(WizardSteps, WholeWizardIsWithinTheCalibrationTolerances) {
    ThreeSteps steps;
    auto& [mag, acc, gyro] = steps;
    ASSERT_TRUE(mag.done() && acc.done() && gyro.done());
    const wizard::WizardResult r = wizard::finishCalibration(mag, acc, gyro, {}, "sim board");
    ASSERT_TRUE(r.accelerometer && r.magnetometer && r.gyroscope);
    EXPECT_EQ(r.profile.board, "sim board");
    // 40 s still: the bias, but no noise model in the profile (gyroscope_step.h).
    EXPECT_FALSE(r.profile.gyroscope_noise.has_value());
    EXPECT_FALSE(gyro.noiseModelForProfile());
    const auto truth = io::truthProfile(demo().spec, demo().sim.sensor, demo().sim.session);
    const calib::ProfileComparison c = calib::compareProfiles(r.profile, truth);
    EXPECT_LT(c.mag_hard_iron_err_pct_field.value(), 0.3);
    EXPECT_LT(c.mag_soft_iron_max_err_pct.value(), 0.3);
    EXPECT_LT(c.accel_bias_max_err_mg.value(), 1.0);
    EXPECT_LT(c.accel_scale_max_err_pct.value(), 0.05);
    EXPECT_LT(c.accel_misalignment_max_err_deg.value(), 0.05);
    EXPECT_LT(c.mag_heading_err_rms_deg.value(), 0.5);
    EXPECT_LT(c.gyro_scale_max_err_pct.value(), 0.5);
}

// A step fed by a replayed flight log fits what is left on top of the calibration that
// corrected the log's readings (corrected_readings.h): each section the wizard fits says which
// of its steps' sources did, and no more. Here the magnetometer and the poses came from a log
// (COMPASS_OFS_X, INS_ACCOFFS_Y, INS_GYROFFS_Z set), the gyro's still recording from the board.
TEST(WizardSteps, SectionsFittedToACorrectedLogSayBy) {
    ThreeSteps steps;
    auto& [mag, acc, gyro] = steps;
    Session log;
    log.setMetadata("source", "ArduPilot DataFlash log");
    log.setMetadata("magnetometer_logged_corrected_by", "COMPASS_OFS_X=50");
    log.setMetadata("accelerometer_logged_corrected_by", "INS_ACCOFFS_Y=0.2");
    log.setMetadata("gyroscope_logged_corrected_by", "INS_GYROFFS_Z=0.003");
    wizard::StepReadings fed_by;
    fed_by.magnetometer.note(log);
    fed_by.accelerometer.note(log);
    fed_by.accelerometer.note(log);  // every batch notes it: each parameter once
    const wizard::WizardResult r =
        wizard::finishCalibration(mag, acc, gyro, {}, "sim board", {}, fed_by);
    ASSERT_TRUE(r.accelerometer && r.magnetometer && r.gyroscope);
    using List = std::vector<std::string>;
    const auto& c = r.fitted_on_corrected_log;
    EXPECT_EQ(c.at("magnetometer"), List{"COMPASS_OFS_X=50"});
    EXPECT_EQ(c.at("accelerometer"), List{"INS_ACCOFFS_Y=0.2"});
    // The gyro's scale and misalignment come from the turns between the log's poses.
    EXPECT_EQ(c.at("gyroscope"), List{"INS_GYROFFS_Z=0.003"});
    EXPECT_EQ(c.count("thermal"), 0u);
    // Fed only by the board's own stream, nothing is said.
    EXPECT_TRUE(
        wizard::finishCalibration(mag, acc, gyro, {}, "sim board").fitted_on_corrected_log.empty());
    // The still recording from the log: the gyro's section, not the thermal one (no step).
    wizard::StepReadings still_only;
    still_only.gyroscope.note(log);
    const auto g = wizard::finishCalibration(mag, acc, gyro, {}, "b", {}, still_only);
    EXPECT_EQ(g.fitted_on_corrected_log.size(), 1u);
    EXPECT_EQ(g.fitted_on_corrected_log.at("gyroscope"), List{"INS_GYROFFS_Z=0.003"});
    // The magnetometer alone from the log: only its section.
    wizard::StepReadings mag_only;
    mag_only.magnetometer.note(log);
    const auto m = wizard::finishCalibration(mag, acc, gyro, {}, "b", {}, mag_only);
    EXPECT_EQ(m.fitted_on_corrected_log.size(), 1u);
    EXPECT_EQ(m.fitted_on_corrected_log.count("magnetometer"), 1u);
}

// Issue 13, point 1, as a new user ran it: the accelerometer step restarted part-way, its poses
// taken again in full, Next pressed late (15 s into the still part that follows: the flat pose
// once more), then the gyro's still recording. The Results replaced the step's 9-parameter fit
// by a refit on a fresh still detection (3.3 mg, 0.52 %, 0.44 deg from the truth). The profile
// must hold the step's own fit and be within the README's tolerances, on ten seeds.
TEST(WizardSteps, ResultsKeepWhatTheStepsShowedOnALateRestartedRun) {
    for (unsigned long seed = 1; seed <= 10; ++seed) {
        const Demo run([seed](sim::SimulationSpec& spec) { spec.seed = seed; });
        const sim::SimulationSpec& spec = run.spec;
        const sim::SimulatedSession& sim = run.sim;
        wizard::MagnetometerStep mag;
        wizard::AccelerometerStep acc;
        wizard::GyroscopeStep gyro;
        run.feed(acc, kPosesBegin, kPosesBegin + 0.4 * (kPosesEnd - kPosesBegin),
                 [] { return false; });
        acc.clear();  // "Restart this step"
        run.feed(acc, kPosesBegin, kPosesEnd + 15.0, [] { return false; });
        ASSERT_TRUE(acc.done()) << "seed " << seed;
        gyro.start(40.0);
        run.feed(gyro, kPosesEnd + 15.0, kStillEnd, [&] { return gyro.readyToFit(); });
        gyro.finish();
        ASSERT_TRUE(gyro.done()) << "seed " << seed;
        const wizard::WizardResult r = wizard::finishCalibration(mag, acc, gyro, {}, "late run");
        ASSERT_TRUE(r.profile.accelerometer.has_value());
        const calib::AccelerometerCalibration& shown = acc.fit()->calibration;
        EXPECT_EQ(r.profile.accelerometer->bias_mps2, shown.bias_mps2) << "seed " << seed;
        EXPECT_EQ(r.profile.accelerometer->scale, shown.scale) << "seed " << seed;
        EXPECT_EQ(r.profile.accelerometer->misalignment_rad, shown.misalignment_rad);
        const auto truth = io::truthProfile(spec, sim.sensor, sim.session);
        const calib::ProfileComparison c = calib::compareProfiles(r.profile, truth);
        EXPECT_LT(c.accel_bias_max_err_mg.value(), 1.0) << "seed " << seed;
        EXPECT_LT(c.accel_scale_max_err_pct.value(), 0.05) << "seed " << seed;
        EXPECT_LT(c.accel_misalignment_max_err_deg.value(), 0.05) << "seed " << seed;
        EXPECT_LT(c.gyro_scale_max_err_pct.value(), 0.5) << "seed " << seed;
    }
}

// Issue 13, point 2: a gyro that turns on with 25 deg/s of bias per axis (the step compared the
// raw rate with 0.1 rad/s and restarted its recording at every sample).
TEST(WizardSteps, WholeWizardWorksWithA25DegPerSecondTurnOnBias) {
    const Demo biased([](sim::SimulationSpec& spec) { spec.gyro_turn_on_bias_dps = 25.0; });
    const sim::SimulationSpec& spec = biased.spec;
    const sim::SimulatedSession& sim = biased.sim;
    wizard::MagnetometerStep mag;
    wizard::AccelerometerStep acc;
    wizard::GyroscopeStep gyro;
    biased.feed(mag, 0.0, kTumbleEnd, [&] { return mag.done(); });
    biased.feed(acc, kPosesBegin, kPosesEnd, [] { return false; });
    gyro.start(40.0);
    biased.feed(gyro, kStillBegin, kStillEnd, [&] { return gyro.readyToFit(); });
    gyro.finish();
    ASSERT_TRUE(mag.done() && acc.done());
    ASSERT_TRUE(gyro.done()) << gyro.lastRestartReason();
    EXPECT_EQ(gyro.restarts(), 0) << gyro.lastRestartReason();
    const wizard::WizardResult r = wizard::finishCalibration(mag, acc, gyro, {}, "biased board");
    ASSERT_TRUE(r.accelerometer && r.magnetometer && r.gyroscope);
    const auto truth = io::truthProfile(spec, sim.sensor, sim.session);
    const calib::ProfileComparison c = calib::compareProfiles(r.profile, truth);
    EXPECT_LT(c.accel_bias_max_err_mg.value(), 1.0);
    EXPECT_LT(c.accel_scale_max_err_pct.value(), 0.05);
    EXPECT_LT(c.accel_misalignment_max_err_deg.value(), 0.05);
    EXPECT_LT(c.mag_heading_err_rms_deg.value(), 0.5);
    EXPECT_LT(c.gyro_scale_max_err_pct.value(), 0.5);
    ASSERT_TRUE(r.profile.gyroscope.has_value());
    // The true bias over the still recording.
    Vec3 bias_truth = Vec3::Zero();
    for (const ImuSample& g : gyro.samples())
        bias_truth +=
            sim.session
                .true_gyro_bias_radps[static_cast<std::size_t>(std::lround(g.t_s * spec.rate_hz))] /
            static_cast<double>(gyro.samples().size());
    EXPECT_LT((r.profile.gyroscope->bias_radps - bias_truth).cwiseAbs().maxCoeff(),
              0.05 * kRadPerDeg);
}

// Issue 13, point 4: the wizard's optional Temperature step, on the simulator's thermal-soak
// (a still raw board warming from 5 to 55 deg C over 40 min, a known cubic bias per axis, no
// wander so that the target is the fit's own error).
TEST(WizardSteps, TemperatureStepFitsTheBiasAgainstTemperature) {
    sim::SimulationSpec spec;
    spec.scenario = "thermal-soak";
    spec.sensor_profile = "raw";
    spec.rate_hz = 50.0;
    spec.seed = 4;
    spec.gyro_bias_wander = false;
    const sim::SimulatedSession soak = sim::simulate(spec);
    wizard::TemperatureStep step;
    EXPECT_FALSE(step.hints().empty());  // what to do, before anything
    step.add(soak.session.samples);      // not recording: nothing taken
    EXPECT_TRUE(step.samples().empty());
    step.start();
    // The true bias at T: the turn-on bias and the thermal curve (no wander here).
    const Vec3 turn_on = soak.session.true_gyro_bias_radps[0] -
                         soak.sensor.thermal.gyroBias(soak.session.samples[0].temp_C);
    auto trueBias = [&](double t_C) -> Vec3 { return turn_on + soak.sensor.thermal.gyroBias(t_C); };
    // The first minute: the bins grow, the span is short of 10 K, no fit yet.
    const std::size_t one_minute = static_cast<std::size_t>(60.0 * spec.rate_hz);
    std::vector<ImuSample> batch;
    for (std::size_t k = 0; k < soak.session.samples.size(); ++k) {
        batch.push_back(soak.session.samples[k]);
        if (batch.size() == 10) {
            step.add(batch);
            batch.clear();
        }
        if (k + 1 == one_minute) {
            EXPECT_GT(step.spanK(), 1.0);
            EXPECT_LT(step.progress(), 1.0);
            EXPECT_GE(step.bins().size(), 2u);
            EXPECT_FALSE(step.readyToFit());  // still recording
        }
    }
    step.add(batch);
    step.stop();
    EXPECT_NEAR(step.minTemperatureC(), 5.0, 0.5);
    EXPECT_NEAR(step.maxTemperatureC(), 55.0, 0.5);
    EXPECT_DOUBLE_EQ(step.progress(), 1.0);
    // Each bin's mean is the true bias there within the noise of its samples.
    for (const auto& bin : step.bins()) {
        ASSERT_GE(bin.samples, calib::ThermalFitOptions{}.min_bin_samples);
        ASSERT_LT((bin.mean_gyro_radps - trueBias(bin.temp_C)).cwiseAbs().maxCoeff(),
                  0.02 * kRadPerDeg)
            << bin.temp_C;
    }
    ASSERT_TRUE(step.readyToFit());
    step.finish();
    ASSERT_TRUE(step.done()) << step.refusal();
    const calib::ThermalCalibration& c = step.fit()->calibration;
    for (double t = c.min_C; t <= c.max_C; t += 0.5)
        EXPECT_LT((c.gyroBias(t) - trueBias(t)).cwiseAbs().maxCoeff(), 0.01 * kRadPerDeg) << t;
    // The result takes the step's fit as it showed it; alone it is enough for a profile.
    const wizard::WizardResult r =
        wizard::finishCalibration(wizard::MagnetometerStep{}, wizard::AccelerometerStep{},
                                  wizard::GyroscopeStep{}, {}, "soak board", step);
    ASSERT_TRUE(r.profile.thermal);
    EXPECT_EQ(r.profile.thermal->gyro_radps[2].coefficients, c.gyro_radps[2].coefficients);
    EXPECT_FALSE(r.profile.accelerometer.has_value());
}

// A board that sends no temperature cannot do the step, and says so; a short warm-up is
// refused with the fit's reason, never fitted.
TEST(WizardSteps, TemperatureStepRefusesWhatItCannotFit) {
    wizard::TemperatureStep step;
    step.start();
    std::vector<ImuSample> without;
    for (int k = 0; k < 500; ++k) {
        ImuSample s;
        s.t_s = 0.01 * k;
        s.acc_mps2 = Vec3(0, 0, -kStandardGravity_mps2);
        without.push_back(s);
    }
    step.add(without);
    EXPECT_EQ(step.samplesWithoutTemperature(), 500u);
    EXPECT_FALSE(step.readyToFit());
    bool said = false;
    for (const std::string& h : step.hints()) said = said || h.find("no temperature") != h.npos;
    EXPECT_TRUE(said);

    step.start();
    std::vector<ImuSample> short_warm = without;
    for (std::size_t k = 0; k < short_warm.size(); ++k) short_warm[k].temp_C = 20.0 + 0.01 * k;
    step.add(short_warm);
    step.stop();
    EXPECT_NEAR(step.spanK(), 4.99, 1e-9);
    ASSERT_TRUE(step.readyToFit());
    step.finish();
    EXPECT_FALSE(step.done());
    EXPECT_FALSE(step.refusal().empty());
    EXPECT_THROW(wizard::finishCalibration(wizard::MagnetometerStep{}, wizard::AccelerometerStep{},
                                           wizard::GyroscopeStep{}, {}, "board", step),
                 calib::CalibrationRefused);
}

// The gyro step over a base profile that keeps a thermal gyro curve: the curve, not the bias,
// corrects every sample with a temperature, so the Results say it was moved to the step's bias
// (calibration_run.h; docs/calibration.md, "A new power-up's gyro bias over a kept curve").
TEST(WizardSteps, TheGyroStepSaysItMovedAKeptThermalCurve) {
    const Demo warm([](sim::SimulationSpec& spec) { spec.temperature_C = std::pair{30.0, 30.0}; });
    calib::CalibrationProfile base;
    calib::ThermalCalibration thermal;
    thermal.min_C = 10.0;
    thermal.max_C = 50.0;
    thermal.has_gyro = true;
    base.thermal = thermal;
    wizard::MagnetometerStep mag;
    wizard::AccelerometerStep acc;
    wizard::GyroscopeStep gyro;
    gyro.start(30.0);
    warm.feed(gyro, kStillBegin, kStillEnd, [&] { return gyro.readyToFit(); });
    gyro.finish();
    ASSERT_TRUE(gyro.done()) << gyro.refusal();
    const wizard::WizardResult r = wizard::finishCalibration(mag, acc, gyro, base, "warm board");
    bool said = false;
    for (const std::string& note : r.notes)
        said |= note.find("gyro: the thermal gyro curve kept moved by") != std::string::npos &&
                note.find("at 30.0 deg C") != std::string::npos;
    EXPECT_TRUE(said);
    ASSERT_TRUE(r.profile.thermal && r.profile.gyroscope);
    EXPECT_LT((r.profile.thermal->gyroBias(30.0) - r.profile.gyroscope->bias_radps).norm(), 1e-12);
}
