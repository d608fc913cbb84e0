// SPDX-License-Identifier: GPL-3.0-or-later
#include <cstdio>
#include <sstream>

#include "cli_support.h"
#include "commands.h"
#include "imuwb/filter_factory.h"
#include "imuwb/io/session_loader.h"
#include "imuwb/reference_alignment.h"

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
    const Args args(argv, {"filter", "reference", "set", "calibration", "align-reference"},
                    {"json", "gyro-noise-from-profile"});
    const std::string& input = args.onePositional("INPUT");
    const std::vector<std::string> names = parseFilterList(args.value("filter", "robust"));
    const std::string ref = args.value("reference", "auto");
    ReferenceChoice choice = ReferenceChoice::Automatic;
    if (ref == "truth")
        choice = ReferenceChoice::Truth;
    else if (ref == "reference" || ref == "autopilot")
        choice = ReferenceChoice::Reference;
    else if (ref != "auto")
        throw UsageError("--reference must be auto, truth, reference or autopilot");

    Session session = io::loadSession(input);
    // A reference from another clock: estimate its offset (auto) or take the user's.
    if (const auto align = args.value("align-reference")) {
        double offset = 0.0;
        if (*align == "auto") {
            const ReferenceOffset r = estimateReferenceOffset(session);
            offset = r.offset_s;
            if (!args.flag("json"))
                std::printf("reference offset %.4f s (correlation %.3f over %zu samples)\n",
                            r.offset_s, r.correlation, r.samples);
        } else {
            offset = args.number("align-reference", 0.0);
        }
        shiftReference(session, offset);
    }
    const CalibrationOption calibrated = applyCalibrationOption(args, session);
    if (!calibrated.report.empty() && !args.flag("json"))
        std::printf("%s\n", calibrated.report.c_str());
    std::vector<EvaluationResult> results;
    for (const std::string& name : names) {
        const auto filter = makeConfiguredFilter(name, args.value("set"), calibrated.gyro_noise);
        results.push_back(evaluate(*filter, session, choice));
    }
    // Scored against the truth, a session's own reference (a flight log's autopilot estimate,
    // e.g. PX4's EKF2) is one more row: the workbench's filters side by side with it.
    const bool against_truth = choice == ReferenceChoice::Truth ||
                               (choice == ReferenceChoice::Automatic && !session.truth.empty());
    if (against_truth && !session.truth.empty() && !session.reference.empty()) {
        EvaluationResult autopilot =
            scoreEstimates(session.reference, session.truth, session.scored);
        autopilot.filter = "autopilot";
        results.push_back(autopilot);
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
