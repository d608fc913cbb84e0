// SPDX-License-Identifier: GPL-3.0-or-later
// Every filter takes any input without crashing; invalid samples never reach the state.
#include <gtest/gtest.h>

#include <limits>
#include <random>

#include "imuwb/evaluation.h"
#include "imuwb/filter_factory.h"
#include "imuwb/sim/simulator.h"

using namespace imuwb;

namespace {

std::vector<ImuSample> staticSamples(double seconds) {
    sim::SimulationSpec spec;
    spec.scenario = "static";
    spec.duration_s = seconds;
    return sim::simulate(spec).session.samples;
}

bool finiteState(const AttitudeFilter& f) {
    return f.attitude().coeffs().allFinite() && f.gyroBias_radps().allFinite() &&
           std::abs(f.attitude().norm() - 1.0) < 1e-9;
}

}  // namespace

class BadInput : public ::testing::TestWithParam<std::string> {};

TEST_P(BadInput, NonFiniteSamplesAreRejectedAndCounted) {
    auto samples = staticSamples(3.0);
    const double nan = std::numeric_limits<double>::quiet_NaN();
    const double inf = std::numeric_limits<double>::infinity();
    samples[50].acc_mps2.x() = nan;
    samples[60].gyro_radps.z() = inf;
    samples[70].mag_uT.y() = -inf;
    samples[80].t_s = nan;
    const auto filter = makeFilter(GetParam());
    std::size_t rejected = 0;
    for (const auto& s : samples) {
        rejected += !filter->update(s);
        ASSERT_TRUE(finiteState(*filter));
    }
    EXPECT_EQ(rejected, 4u);
    EXPECT_EQ(filter->rejections().non_finite, 4u);
}

TEST_P(BadInput, BadTimeStepsAreRejectedAndTheStreamRecovers) {
    auto samples = staticSamples(5.0);
    samples[100].t_s = samples[99].t_s;                                           // dt = 0
    samples[200].t_s = samples[199].t_s - 0.5;                                    // negative
    for (std::size_t i = 300; i < samples.size(); ++i) samples[i].t_s += 1000.0;  // huge gap
    const auto filter = makeFilter(GetParam());
    std::size_t rejected = 0;
    for (const auto& s : samples) {
        rejected += !filter->update(s);
        ASSERT_TRUE(finiteState(*filter));
    }
    EXPECT_EQ(filter->rejections().bad_time_step, 3u);
    EXPECT_EQ(rejected, 3u);
}

// Measured (issue 16's pty runs): a 2.5 s hole in a tumbling board's stream (the pty's buffer
// full before the recorder opened it) left the robust EKF 64 deg off for the rest of the
// recording: the time base restarted but the attitude stayed where the gap began, and the
// gates then refused the acc/mag corrections as outliers. After a gap longer than the gate's
// max_dt the EKFs take their attitude again from acc/mag, keeping their gyro biases.
TEST_P(BadInput, AnOutageDuringMotionIsRecoveredFrom) {
    if (GetParam() == "gyro") GTEST_SKIP() << "gyro-only integration has nothing to recover from";
    sim::SimulationSpec spec;
    spec.scenario = "tumble";
    spec.duration_s = 40.0;
    const auto sim = sim::simulate(spec);
    const auto filter = makeFilter(GetParam());
    double worst_late_deg = 0.0;
    for (std::size_t i = 0; i < sim.session.samples.size(); ++i) {
        const double t = sim.session.samples[i].t_s;
        if (t > 10.0 && t < 12.5) continue;  // the outage, while the board turns
        filter->update(sim.session.samples[i]);
        if (t > 20.0)
            worst_late_deg = std::max(
                worst_late_deg, filter->attitude().angularDistance(sim.session.truth[i]) * 57.2958);
    }
    EXPECT_LT(worst_late_deg, 5.0) << GetParam();
}

TEST_P(BadInput, ZeroAndSaturatedVectorsNeverCorruptTheState) {
    auto samples = staticSamples(5.0);
    for (std::size_t i = 100; i < 150; ++i) samples[i].acc_mps2.setZero();
    for (std::size_t i = 150; i < 200; ++i) samples[i].mag_uT.setZero();
    for (std::size_t i = 200; i < 210; ++i) samples[i].acc_mps2.x() = 156.9;    // at full scale
    for (std::size_t i = 210; i < 220; ++i) samples[i].gyro_radps.y() = -34.9;  // at full scale
    for (std::size_t i = 220; i < 225; ++i) samples[i].gyro_radps.x() = 1e300;  // garbage
    const auto filter = makeFilter(GetParam());
    for (const auto& s : samples) {
        filter->update(s);
        ASSERT_TRUE(finiteState(*filter));
    }
    const RejectionCounts& r = filter->rejections();
    EXPECT_EQ(r.zero_acc, 50u);
    EXPECT_EQ(r.zero_mag, 50u);
    EXPECT_EQ(r.saturated_acc, 10u);
    EXPECT_EQ(r.saturated_gyro, 10u);
    EXPECT_EQ(r.implausible, 5u);
}

TEST_P(BadInput, RandomGarbageKeepsTheEstimateFinite) {
    std::mt19937_64 rng(42);
    std::uniform_real_distribution<double> wide(-1e9, 1e9), pick(0.0, 1.0);
    const double specials[] = {0.0,
                               -0.0,
                               1e-300,
                               -1e300,
                               std::numeric_limits<double>::quiet_NaN(),
                               std::numeric_limits<double>::infinity(),
                               std::numeric_limits<double>::denorm_min()};
    const auto filter = makeFilter(GetParam());
    double t = 0.0;
    for (int i = 0; i < 20000; ++i) {
        ImuSample s;
        t += pick(rng) < 0.05 ? wide(rng) * 1e-9 : 0.01;
        s.t_s = t;
        for (Vec3* v : {&s.acc_mps2, &s.gyro_radps, &s.mag_uT})
            for (int k = 0; k < 3; ++k)
                (*v)(k) =
                    pick(rng) < 0.1 ? specials[static_cast<int>(pick(rng) * 7)] : wide(rng) * 1e-7;
        filter->update(s);
        ASSERT_TRUE(finiteState(*filter)) << "after sample " << i;
    }
}

INSTANTIATE_TEST_SUITE_P(AllFilters, BadInput, ::testing::ValuesIn(filterNames()),
                         [](const auto& param_info) {
                             std::string n = param_info.param;
                             for (char& c : n)
                                 if (c == '-') c = '_';
                             return n;
                         });
