// SPDX-License-Identifier: GPL-3.0-or-later
#include <cstdio>
#include <numbers>

#include "cli_support.h"
#include "commands.h"
#include "imuwb/filter_factory.h"
#include "imuwb/io/estimate_csv.h"
#include "imuwb/io/session_loader.h"

namespace imuwb::cli {

int runEstimate(const ArgList& argv) {
    const Args args(argv, {"filter", "o", "output", "set", "calibration", "board-rotation"},
                    {"gyro-noise-from-profile"});
    const std::string& input = args.onePositional("INPUT");
    const auto out = args.output({input, args.value("calibration", "")});
    if (!out) throw UsageError("missing -o OUT.csv");
    const std::string filter_name = args.value("filter", "robust");
    Session session = loadInput(input);
    const CalibrationOption calibrated = applyCalibrationOption(args, session);
    const std::unique_ptr<AttitudeFilter> filter =
        makeConfiguredFilter(filter_name, args.value("set"), calibrated.gyro_noise);
    if (!calibrated.report.empty()) std::printf("%s\n", calibrated.report.c_str());
    io::EstimateTrace trace;
    trace.filter = filter->name();
    trace.source = input;
    trace.rows.reserve(session.samples.size());
    for (const ImuSample& s : session.samples) {
        const bool accepted = filter->update(s);
        trace.rows.push_back({s.t_s, accepted && filter->initialised(), filter->attitude(),
                              filter->gyroBias_radps()});
    }
    io::writeEstimateCsv(trace, *out);
    const RejectionCounts& rej = filter->rejections();
    std::printf(
        "wrote %s: %zu samples through '%s', %zu rejected (non-finite %zu, bad time step "
        "%zu)\n",
        out->c_str(), session.samples.size(), trace.filter.c_str(), rej.samplesRejected(),
        rej.non_finite, rej.bad_time_step);
    return 0;
}

}  // namespace imuwb::cli
