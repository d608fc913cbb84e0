// SPDX-License-Identifier: GPL-3.0-or-later
#include <gtest/gtest.h>

#include "imuwb/evaluation.h"
#include "imuwb/reference_alignment.h"
#include "imuwb/sim/simulator.h"

using namespace imuwb;

namespace {

// A tumble whose reference is the truth seen `lag_s` late (another board's clock).
Session laggingReference(double lag_s) {
    sim::SimulationSpec spec;
    spec.scenario = "tumble";
    spec.duration_s = 40.0;
    Session s = sim::simulate(spec).session;
    s.reference = s.truth;
    shiftReference(s, s.reference, -lag_s);
    return s;
}

}  // namespace

TEST(ReferenceAlignment, FindsTheLagOfAReferenceOnAnotherClock) {
    for (const double lag : {0.0, 0.153, -0.4, 1.2}) {
        Session s = laggingReference(lag);
        const ReferenceOffset r = estimateReferenceOffset(s, s.reference);
        EXPECT_NEAR(r.offset_s, lag, 0.005) << "lag " << lag;
        EXPECT_GT(r.correlation, 0.9);
        shiftReference(s, s.reference, r.offset_s);
        // Aligned, the reference is the truth again (to the interpolation and the estimate).
        const EvaluationResult e = scoreEstimates(s.reference, s.truth, s, {});
        EXPECT_LT(e.total_rmse_deg, 0.3) << "lag " << lag;
    }
}

TEST(ReferenceAlignment, RefusesAStillSession) {
    sim::SimulationSpec spec;
    spec.scenario = "static";
    spec.duration_s = 20.0;
    Session s = sim::simulate(spec).session;
    s.reference = s.truth;
    EXPECT_THROW(estimateReferenceOffset(s, s.reference), std::invalid_argument);
    Session none = s;
    none.reference.clear();
    EXPECT_THROW(estimateReferenceOffset(none, none.reference), std::invalid_argument);
}

// Attitudes that are not one per sample cannot be shifted on the session's clock. The shift
// returned without a word, and `evaluate --align-reference SECONDS` then reported the offset as
// applied (`reference_offset_s`) to a reference it had not moved.
TEST(ReferenceAlignment, AShiftOfAttitudesThatAreNotOnePerSampleIsRefused) {
    sim::SimulationSpec spec;
    spec.scenario = "static";
    spec.duration_s = 2.0;
    const Session s = sim::simulate(spec).session;
    for (const std::size_t count : {std::size_t{0}, s.samples.size() - 1, s.samples.size() + 1}) {
        std::vector<Quat> attitudes(count, Quat::Identity());
        const std::vector<Quat> before = attitudes;
        EXPECT_THROW(shiftReference(s, attitudes, 0.1), std::invalid_argument) << count;
        EXPECT_EQ(attitudes.size(), before.size()) << count;
    }
}
