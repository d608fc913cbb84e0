// SPDX-License-Identifier: GPL-3.0-or-later
#include <cstdio>
#include <sstream>

#include "cli_support.h"
#include "commands.h"
#include "imuwb/filter_factory.h"
#include "imuwb/io/session_loader.h"

namespace imuwb::cli {

// "all" or a comma-separated list of filter names, each checked.
std::vector<std::string> parseFilterList(const std::string& spec) {
    if (spec == "all") return filterNames();
    std::vector<std::string> names;
    std::stringstream ss(spec);
    for (std::string name; std::getline(ss, name, ',');) {
        try {
            makeFilter(name);
        } catch (const std::invalid_argument& e) {
            throw UsageError(e.what());
        }
        names.push_back(name);
    }
    if (names.empty()) throw UsageError("--filter needs at least one name");
    return names;
}

int runEvaluate(const ArgList& argv) {
    const Args args(argv, {"filter", "reference", "set", "calibration"}, {"json"});
    const std::string& input = args.onePositional("INPUT");
    const std::vector<std::string> names = parseFilterList(args.value("filter", "robust"));
    const std::string ref = args.value("reference", "auto");
    ReferenceChoice choice = ReferenceChoice::Automatic;
    if (ref == "truth")
        choice = ReferenceChoice::Truth;
    else if (ref == "reference")
        choice = ReferenceChoice::Reference;
    else if (ref != "auto")
        throw UsageError("--reference must be auto, truth or reference");

    Session session = io::loadSession(input);
    const std::string calibrated = applyCalibrationOption(args, session);
    if (!calibrated.empty() && !args.flag("json")) std::printf("%s\n", calibrated.c_str());
    std::vector<EvaluationResult> results;
    for (const std::string& name : names) {
        const auto filter = makeConfiguredFilter(name, args.value("set"));
        results.push_back(evaluate(*filter, session, choice));
    }
    if (args.flag("json")) {
        for (const auto& r : results) std::printf("%s\n", evaluationJson(r).c_str());
    } else if (results.size() == 1) {
        std::printf("%s: %s", input.c_str(), formatEvaluation(results.front()).c_str());
    } else {
        std::printf("%s (RMSE in deg, BROAD definitions)\n%s", input.c_str(),
                    formatComparisonTable(results).c_str());
    }
    return 0;
}

}  // namespace imuwb::cli
