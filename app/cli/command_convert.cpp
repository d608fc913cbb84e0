// SPDX-License-Identifier: GPL-3.0-or-later
#include <cstdio>
#include <stdexcept>

#include "cli_support.h"
#include "commands.h"
#include "imuwb/io/session_csv.h"
#include "imuwb/io/session_loader.h"
#include "imuwb/io/text_log.h"

namespace imuwb::cli {

namespace {

// `--columns auto|MAPPING [--rate HZ]`: another tool's text log (text_log.h).
int convertTextLog(const Args& args, const std::string& input, const std::string& out) {
    const std::string columns = *args.value("columns");
    std::optional<double> rate_hz;
    if (args.value("rate")) rate_hz = args.number("rate", 0.0, 0.1, 100000.0);
    io::TextLog log;
    try {
        log = io::readTextLog(input, columns, rate_hz);
    } catch (const std::invalid_argument& e) {
        throw UsageError(std::string("--columns ") + columns + ": " + e.what());
    }
    io::writeSessionCsv(log.session, out);
    std::printf("wrote %s: %zu samples from %s (%s)\n", out.c_str(), log.session.samples.size(),
                input.c_str(),
                rate_hz
                    ? "no time column: 1 / --rate apart"
                    : (log.layout.empty() ? "time column in the unit its header or mapping states"
                                          : log.layout.c_str()));
    if (log.lines_rejected > 0 || log.samples_flagged > 0)
        std::printf(
            "  %llu lines not read as samples (a header, a cut line, a reading beyond any "
            "sensor's range), %llu samples flagged as damaged\n",
            static_cast<unsigned long long>(log.lines_rejected),
            static_cast<unsigned long long>(log.samples_flagged));
    // Without a clock the samples are counted off at the rate: a line not read is a sample the
    // count skips, and the times after it are one period early.
    if (rate_hz && log.lines_rejected > 0)
        std::printf(
            "  without a time column, each line not read puts the samples after it one "
            "period (1 / --rate) early\n");
    return 0;
}

}  // namespace

int runConvert(const ArgList& argv) {
    const Args args(argv, {"o", "output", "columns", "rate"}, {});
    const std::string& input = args.onePositional("INPUT");
    const auto out = args.output({input});
    if (!out) throw UsageError("missing -o SESSION.csv");
    if (args.value("columns")) return convertTextLog(args, input, *out);
    if (args.value("rate")) throw UsageError("--rate goes with --columns (a text log)");
    const Session session = loadInput(input);
    io::writeSessionCsv(session, *out);
    std::printf("wrote %s: %zu samples from %s\n", out->c_str(), session.samples.size(),
                input.c_str());
    return 0;
}

}  // namespace imuwb::cli
