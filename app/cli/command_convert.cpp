// SPDX-License-Identifier: GPL-3.0-or-later
#include <cstdio>

#include "cli_support.h"
#include "commands.h"
#include "imuwb/io/session_csv.h"
#include "imuwb/io/session_loader.h"

namespace imuwb::cli {

int runConvert(const ArgList& argv) {
    const Args args(argv, {"o", "output"}, {});
    const std::string& input = args.onePositional("INPUT");
    const auto out = args.output({input});
    if (!out) throw UsageError("missing -o SESSION.csv");
    const Session session = loadInput(input);
    io::writeSessionCsv(session, *out);
    std::printf("wrote %s: %zu samples from %s\n", out->c_str(), session.samples.size(),
                input.c_str());
    return 0;
}

}  // namespace imuwb::cli
