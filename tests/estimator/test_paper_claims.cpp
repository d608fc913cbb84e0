// SPDX-License-Identifier: GPL-3.0-or-later
// Ye, Du, Wang (2012), experiment 2: the board held at constant tilt and pushed back and forth.
// The estimator that ignores kinetic acceleration swings far; the paper's EKF stays within
// +-5 deg; the robust filter within +-2 deg. Fixed seed; numbers in docs/estimator.md.
#include <gtest/gtest.h>

#include <numbers>

#include "imuwb/evaluation.h"
#include "imuwb/filter_factory.h"
#include "imuwb/sim/simulator.h"

using namespace imuwb;

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

// Largest roll or pitch error [deg] over the session.
double peakTiltError(const std::string& filter_name, const Session& s) {
    const auto filter = makeFilter(filter_name);
    const auto est = runFilter(*filter, s.samples);
    double peak = 0.0;
    for (std::size_t i = 0; i < est.size(); ++i) {
        if (isMissing(est[i])) continue;
        const EulerZyx a = eulerFromQuat(est[i]), b = eulerFromQuat(s.truth[i]);
        peak = std::max(
            {peak, std::abs(a.roll_rad - b.roll_rad), std::abs(a.pitch_rad - b.pitch_rad)});
    }
    return peak / kDeg;
}

Session paperExperiment() {
    sim::SimulationSpec spec;
    spec.scenario = "paper-linear-accel";
    spec.seed = 1;
    return sim::simulate(spec).session;
}

}  // namespace

TEST(PaperClaims, NaiveFilterSwingsUnderLinearAcceleration) {
    EXPECT_GT(peakTiltError("paper-naive", paperExperiment()), 10.0);
}

TEST(PaperClaims, PaperFilterStaysWithinFiveDegrees) {
    EXPECT_LT(peakTiltError("paper", paperExperiment()), 5.0);
}

TEST(PaperClaims, RobustFilterStaysWithinTwoDegrees) {
    EXPECT_LT(peakTiltError("robust", paperExperiment()), 2.0);
}
