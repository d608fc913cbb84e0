// SPDX-License-Identifier: GPL-3.0-or-later
#include <algorithm>
#include <cstdio>
#include <sstream>

#include "cli_support.h"
#include "commands.h"
#include "imuwb/filter_factory.h"
#include "imuwb/io/session_loader.h"
#include "imuwb/magnetometer_check.h"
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

namespace {

// --from / --to: seconds from the session's start; --from >= 0, --to > --from.
void parseScoredWindow(const Args& args, EvaluationOptions& options) {
    if (args.value("from")) {
        options.from_s = args.number("from", 0.0);
        if (!(options.from_s >= 0.0))
            throw UsageError("--from must be a time >= 0 s from the session's start");
    }
    if (args.value("to")) {
        options.to_s = args.number("to", 0.0);
        if (!(options.to_s > std::max(options.from_s, 0.0)))
            throw UsageError("--to must be a time after --from (and after 0 s)");
    }
}

}  // namespace

int runEvaluate(const ArgList& argv) {
    const Args args(argv,
                    {"filter", "reference", "set", "calibration", "board-rotation",
                     "align-reference", "from", "to"},
                    {"json", "gyro-noise-from-profile"});
    const std::string& input = args.onePositional("INPUT");
    const std::vector<std::string> names = parseFilterList(args.value("filter", "robust"));
    const std::string ref = args.value("reference", "auto");
    EvaluationOptions options;
    if (ref == "truth")
        options.reference = ReferenceChoice::Truth;
    else if (ref == "reference" || ref == "autopilot")
        options.reference = ReferenceChoice::Reference;
    else if (ref != "auto")
        throw UsageError("--reference must be auto, truth, reference or autopilot");
    parseScoredWindow(args, options);

    Session session = loadInput(input);
    // A multi-device session whose reference device could not be aligned has no reference
    // (session_loader.h): say so, rather than "neither a true nor a reference attitude".
    if (const std::string* device = io::unalignedReferenceDevice(session)) {
        if (session.truth.empty() || options.reference == ReferenceChoice::Reference)
            throw std::runtime_error(input + ": the reference device " + *device +
                                     "; there is nothing to score against");
        std::fprintf(stderr, "%s: the reference device %s; scored against the truth\n",
                     input.c_str(), device->c_str());
    }
    // A reference from another clock (a second board, an optical system's truth): estimate its
    // offset (auto) or take the user's; what is aligned is what will be scored.
    double offset = 0.0;
    if (const auto align = args.value("align-reference")) {
        std::vector<Quat>& scored = scoringReference(session, options.reference);
        const char* what = &scored == &session.truth ? "truth" : "reference";
        if (*align == "auto") {
            const ReferenceOffset r = estimateReferenceOffset(session, scored);
            offset = r.offset_s;
            if (!args.flag("json"))
                std::printf("%s offset %.4f s (correlation %.3f over %zu samples)\n", what,
                            r.offset_s, r.correlation, r.samples);
        } else {
            offset = args.number("align-reference", 0.0, -60.0, 60.0);
        }
        shiftReference(session, scored, offset);
    }
    const CalibrationOption calibrated = applyCalibrationOption(args, session);
    if (!calibrated.report.empty() && !args.flag("json"))
        std::printf("%s\n", calibrated.report.c_str());
    // No usable magnetometer: every filter runs in 6D, and a 6D heading is only relative.
    const MagnetometerCheck magnetometer = checkMagnetometer(session.samples);
    if (!magnetometer.usable) {
        removeMagnetometer(session.samples);
        options.align_initial_heading = true;
        std::fprintf(stderr,
                     "%s: no usable magnetometer (%s): the filters run in 6D, without heading "
                     "correction, and the heading is scored from the reference's at the first "
                     "scored sample\n",
                     input.c_str(), magnetometer.reason.c_str());
    }
    // Scored against another estimator's output (an autopilot's EKF, a reference device), the
    // gyro alone shows whether aiding did better or worse than no aiding.
    const std::vector<Quat>& reference = scoringReference(session, options.reference);
    const bool against_estimate = &reference == &session.reference;
    std::vector<EvaluationResult> results;
    for (const std::string& name : names) {
        const auto filter = makeConfiguredFilter(name, args.value("set"), calibrated.gyro_noise);
        results.push_back(evaluate(*filter, session, options));
    }
    if (against_estimate && std::find(names.begin(), names.end(), "gyro") == names.end()) {
        const auto gyro = makeFilter("gyro");
        results.push_back(evaluate(*gyro, session, options));
    }
    // Scored against the truth, a session's own reference (a flight log's autopilot estimate,
    // e.g. PX4's EKF2) is one more row: the workbench's filters side by side with it.
    if (!against_estimate && !session.reference.empty()) {
        EvaluationOptions autopilot_options = options;
        autopilot_options.align_initial_heading = false;
        try {
            EvaluationResult autopilot =
                scoreEstimates(session.reference, session.truth, session, autopilot_options);
            autopilot.filter = "autopilot";
            autopilot.reference = "truth";
            results.push_back(autopilot);
        } catch (const NothingScored&) {
            // The autopilot's estimate does not cover the scored part: no row for it.
        }
    }
    for (EvaluationResult& r : results) r.reference_offset_s = offset;
    const char* presence = magnetometer.usable ? "present" : "absent";
    if (args.flag("json")) {
        for (const auto& r : results) std::printf("%s\n", evaluationJson(r, presence).c_str());
    } else if (results.size() == 1) {
        std::printf("%s: %s", input.c_str(), formatEvaluation(results.front()).c_str());
    } else {
        std::printf("%s (RMSE in deg, BROAD definitions, against the %s, %.3f-%.3f s)\n%s",
                    input.c_str(), results.front().reference.c_str(), results.front().scored_from_s,
                    results.front().scored_to_s, formatComparisonTable(results).c_str());
    }
    return 0;
}

}  // namespace imuwb::cli
