// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// All the development data the robust filter's defaults may be chosen on, as trials that can
// be scored one by one (for leave-one-trial-out cross-validation, robust_cross_validation.cpp):
//   the ten BROAD trials (optical truth), the three PX4 sample logs and the two real PX4
//   flights in ../shared (PX4's own estimate as the reference; the simulator log's truth), and
//   the simulator's scenarios (truth).

#include <string>
#include <vector>

#include "imuwb/attitude_ekf.h"
#include "imuwb/evaluation.h"

namespace imuwb::bench {

struct DevelopmentTrial {
    std::string name;
    std::string group;  // "broad", "px4" or "simulator"
    Session session;
    EvaluationOptions options;
    // Whether the reference's heading can be trusted (a bench log indoors: it cannot).
    bool heading_scored = true;
};

// Throws std::runtime_error naming a file that is missing or unreadable.
std::vector<DevelopmentTrial> loadDevelopmentTrials(const std::string& shared_dir);

struct TrialScore {
    double total_deg = 0.0, inclination_deg = 0.0, inclination_p99_deg = 0.0;
};

TrialScore scoreTrial(const AttitudeEkfConfig& config, const DevelopmentTrial& trial);

// What the tuning minimises for one trial: log total + log inclination RMSE (twice the
// inclination where the heading is not scored). Logs weigh relative changes alike on every
// trial, so neither a flight's tens of degrees nor a slow rotation's tenths dominate.
double trialLoss(const TrialScore& score, const DevelopmentTrial& trial);

}  // namespace imuwb::bench
