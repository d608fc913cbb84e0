// SPDX-License-Identifier: GPL-3.0-or-later
#include <cstdio>
#include <filesystem>

#include "cli_support.h"
#include "commands.h"
#include "imuwb/filter_factory.h"
#include "imuwb/io/atomic_file.h"
#include "imuwb/io/session_csv.h"
#include "imuwb/io/truth_json.h"
#include "imuwb/sim/simulator.h"

namespace imuwb::cli {

// The paper's experiments on the built-in simulated board: every filter on every scenario,
// with the sessions written out so they can be replayed and inspected.
int runDemo(const ArgList& argv) {
    const Args args(argv, {"output", "seed"}, {});
    const std::filesystem::path dir = args.value("output", "build/demo");
    const long seed = args.integer("seed", 1);
    std::filesystem::create_directories(dir);

    struct Scenario {
        const char* name;
        const char* what;
    };
    const Scenario scenarios[] = {
        {"paper-linear-accel", "board level, pushed back and forth with 0.3-0.5 g (paper Fig. 3)"},
        {"hover", "multirotor: accelerating flight, then hover with gusts (paper Fig. 2)"},
        {"tumble", "slow rotation through all orientations"},
    };
    std::printf("IMU Workbench demo: the simulated board through every filter (seed %ld)\n", seed);
    for (const Scenario& sc : scenarios) {
        sim::SimulationSpec spec;
        spec.scenario = sc.name;
        spec.seed = static_cast<unsigned long>(seed);
        const sim::SimulatedSession sim = sim::simulate(spec);
        const std::string path = (dir / (std::string(sc.name) + ".csv")).string();
        io::writeSessionCsv(sim.session, path);
        io::writeFileAtomically(io::truthPathFor(path),
                                io::formatTruthJson(spec, sim.sensor, sim.session));

        std::vector<EvaluationResult> results;
        for (const std::string& name : filterNames()) {
            const auto filter = makeFilter(name);
            results.push_back(evaluate(*filter, sim.session));
        }
        std::printf("\n== %s: %s\n   %zu samples at 100 Hz, written to %s\n", sc.name, sc.what,
                    sim.session.samples.size(), path.c_str());
        std::printf("%s", formatComparisonTable(results).c_str());
    }
    std::printf("\nReplay any of them: imu-workbench-cli evaluate %s --filter all\n",
                (dir / "paper-linear-accel.csv").c_str());
    return 0;
}

}  // namespace imuwb::cli
