// SPDX-License-Identifier: GPL-3.0-or-later
#include "development_data.h"

#include <cmath>
#include <filesystem>
#include <stdexcept>

#include "imuwb/filter_factory.h"
#include "imuwb/io/session_loader.h"
#include "imuwb/sim/simulator.h"

namespace imuwb::bench {

namespace {

DevelopmentTrial fileTrial(const std::string& path, const std::string& group) {
    if (!std::filesystem::exists(path))
        throw std::runtime_error(path + ": development data missing");
    DevelopmentTrial t;
    t.name = std::filesystem::path(path).stem().string();
    t.group = group;
    t.session = io::loadSession(path);
    return t;
}

// Seeds and rates the tests do not use (they use seeds 1-7 at 100 Hz), so the defaults are not
// chosen on the tests' own sessions.
DevelopmentTrial simulatedTrial(const std::string& scenario, double rate_hz, unsigned long seed) {
    sim::SimulationSpec spec;
    spec.scenario = scenario;
    spec.rate_hz = rate_hz;
    spec.seed = seed;
    DevelopmentTrial t;
    t.name = scenario + "@" + std::to_string(static_cast<int>(rate_hz)) + "Hz";
    t.group = "simulator";
    t.session = sim::simulate(spec).session;
    return t;
}

}  // namespace

std::vector<DevelopmentTrial> loadDevelopmentTrials(const std::string& shared) {
    std::vector<DevelopmentTrial> trials;
    const std::string broad = shared + "/datasets/broad";
    std::vector<std::string> mats;
    for (const auto& e : std::filesystem::directory_iterator(broad))
        if (e.path().extension() == ".mat") mats.push_back(e.path().string());
    std::sort(mats.begin(), mats.end());
    for (const std::string& m : mats) trials.push_back(fileTrial(m, "broad"));

    for (const char* log : {"px4-ulog/sample_logging_tagged_and_default_params.ulg",
                            "px4-ulog/sample_px4_events.ulg", "px4-ulog/sample_log_small.ulg",
                            "px4-flights/ekf_failure.ulg", "px4-flights/battery_brownout.ulg"}) {
        DevelopmentTrial t = fileTrial(shared + "/datasets/" + log, "px4");
        // A bench indoors: EKF2's heading there follows a disturbed field its own way
        // (docs/flight-logs.md).
        if (t.name == "sample_log_small") t.heading_scored = false;
        // The flight crashes at 65 s; what follows is not flight.
        if (t.name == "ekf_failure") t.options.to_s = 60.0;
        trials.push_back(std::move(t));
    }

    trials.push_back(simulatedTrial("paper-linear-accel", 100.0, 11));
    trials.push_back(simulatedTrial("tumble", 100.0, 11));
    trials.push_back(simulatedTrial("hover", 200.0, 11));
    trials.push_back(simulatedTrial("vibrating-hover", 250.0, 11));
    trials.push_back(simulatedTrial("vibrating-hover", 1000.0, 12));
    return trials;
}

TrialScore scoreTrial(const AttitudeEkfConfig& config, const DevelopmentTrial& trial) {
    const auto filter = makeFilter(config);
    const EvaluationResult r = evaluate(*filter, trial.session, trial.options);
    return {r.total_rmse_deg, r.inclination_rmse_deg, r.inclination_p99_deg};
}

double trialLoss(const TrialScore& s, const DevelopmentTrial& trial) {
    const double incl = std::log(std::max(s.inclination_deg, 1e-3));
    if (!trial.heading_scored) return 2.0 * incl;
    return std::log(std::max(s.total_deg, 1e-3)) + incl;
}

}  // namespace imuwb::bench
