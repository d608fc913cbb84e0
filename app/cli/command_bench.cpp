// SPDX-License-Identifier: GPL-3.0-or-later
#include <algorithm>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "cli_support.h"
#include "commands.h"
#include "imuwb/filter_factory.h"
#include "imuwb/sim/simulator.h"

namespace imuwb::cli {

std::vector<std::string> parseFilterList(const std::string& spec);

// Median of repeated runs over one simulated tumble, on the calling thread (one core).
int runBench(const ArgList& argv) {
    const Args args(argv, {"filter", "seconds", "repeats", "set"}, {"json"});
    const std::vector<std::string> names = parseFilterList(args.value("filter", "all"));
    sim::SimulationSpec spec;
    spec.scenario = "tumble";
    spec.duration_s = args.number("seconds", 300.0, 1.0, 86400.0);
    const long repeats = args.integer("repeats", 5, 1, 1000);
    const std::vector<ImuSample> samples = sim::simulate(spec).session.samples;

    for (const std::string& name : names) {
        // --set as for evaluate: the cost of a configuration, not only of the defaults.
        const auto filter = makeConfiguredFilter(name, args.value("set"), std::nullopt);
        std::vector<double> rates;
        for (long r = 0; r < repeats; ++r) {
            filter->reset();
            double seconds = 0.0;
            runFilter(*filter, samples, &seconds);
            rates.push_back(static_cast<double>(samples.size()) / seconds);
        }
        std::sort(rates.begin(), rates.end());
        const double median = rates[rates.size() / 2];
        if (args.flag("json")) {
            nlohmann::ordered_json j{{"filter", name}, {"samples_per_second", median}};
            if (const auto sets = args.value("set")) j["set"] = *sets;
            std::printf("%s\n", j.dump().c_str());
        } else {
            std::printf("%-12s %12.0f samples/s (median of %ld runs over %zu samples)\n",
                        name.c_str(), median, repeats, samples.size());
        }
    }
    return 0;
}

}  // namespace imuwb::cli
