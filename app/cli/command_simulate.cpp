// SPDX-License-Identifier: GPL-3.0-or-later
#include <algorithm>
#include <cstdio>

#include "cli_support.h"
#include "commands.h"
#include "imuwb/io/atomic_file.h"
#include "imuwb/io/session_csv.h"
#include "imuwb/io/truth_json.h"
#include "imuwb/sim/simulator.h"
#include "imuwb/sim/trajectory.h"

namespace imuwb::cli {

std::string simulateDetails() { return "scenarios: " + commaSeparated(sim::scenarioNames()); }

int runSimulate(const ArgList& argv) {
    const Args args(argv,
                    {"scenario", "rate", "duration", "seed", "sensor", "gyro-bias",
                     "board-rotation", "temperature", "o", "output"},
                    {"quantise"});
    if (!args.positional().empty())
        throw UsageError("unexpected argument '" + args.positional().front() + "'");
    sim::SimulationSpec spec;
    spec.scenario = args.value("scenario", spec.scenario);
    // A wrong name is a usage error (exit 2), as every other option's is.
    if (const std::vector<std::string> known = sim::scenarioNames();
        std::find(known.begin(), known.end(), spec.scenario) == known.end()) {
        throw UsageError("--scenario " + spec.scenario + " is not one of " + commaSeparated(known));
    }
    spec.rate_hz = args.number("rate", spec.rate_hz, 1.0, 1000.0);
    spec.duration_s = args.number("duration", spec.duration_s, 0.01, 172800.0);
    const long seed = args.integer("seed", static_cast<long>(spec.seed));
    if (seed < 0) throw UsageError("--seed must not be negative");
    spec.seed = static_cast<unsigned long>(seed);
    spec.sensor_profile = args.value("sensor", spec.sensor_profile);
    spec.quantise = args.flag("quantise");
    if (args.value("gyro-bias"))
        spec.gyro_turn_on_bias_dps = args.number("gyro-bias", 0.0, 0.0, 100.0);
    spec.board_rotation = args.value("board-rotation", spec.board_rotation);
    if (const auto t = args.value("temperature")) {
        const auto colon = t->find(':');
        // The whole of each side a number: "5x:55" is not 5 to 55.
        auto whole = [](const std::string& text) {
            std::size_t used = 0;
            const double v = std::stod(text, &used);
            if (used != text.size()) throw std::invalid_argument(text);
            return v;
        };
        try {
            if (colon == std::string::npos) throw std::invalid_argument(*t);
            spec.temperature_C = std::pair{whole(t->substr(0, colon)), whole(t->substr(colon + 1))};
        } catch (const std::exception&) {
            throw UsageError("--temperature " + *t + ": give FROM:TO in deg C, each in -40..125");
        }
    }
    const auto out = args.output();
    if (!out) throw UsageError("missing -o FILE.csv");

    const sim::SimulatedSession sim = sim::simulate(spec);
    io::writeSessionCsv(sim.session, *out);
    const std::string truth = io::truthPathFor(*out);
    io::writeFileAtomically(truth, io::formatTruthJson(spec, sim.sensor, sim.session));
    std::printf("wrote %s (%zu samples, %.1f s at %g Hz) and %s\n", out->c_str(),
                sim.session.samples.size(), sim.session.samples.back().t_s, spec.rate_hz,
                truth.c_str());
    return 0;
}

}  // namespace imuwb::cli
