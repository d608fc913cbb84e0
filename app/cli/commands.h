// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// The CLI's subcommands; each takes the arguments after its name and returns the exit code
// (0 done, 1 failed with a message on stderr, 2 wrong usage).

#include <string>
#include <vector>

namespace imuwb::cli {

using ArgList = std::vector<std::string>;

int runSimulate(const ArgList& args);
std::string simulateDetails();  // the scenarios, for `simulate --help`
int runEstimate(const ArgList& args);
int runEvaluate(const ArgList& args);
int runBench(const ArgList& args);
int runDemo(const ArgList& args);
int runConvert(const ArgList& args);
int runCalibrate(const ArgList& args);
int runCompare(const ArgList& args);
int runAlign(const ArgList& args);
int runBoards(const ArgList& args);
int runExport(const ArgList& args);
int runBoard(const ArgList& args);
int runRecord(const ArgList& args);
int runReplay(const ArgList& args);
int runPorts(const ArgList& args);
int runInfo(const ArgList& args);
int runSendCalibration(const ArgList& args);

}  // namespace imuwb::cli
