// SPDX-License-Identifier: GPL-3.0-or-later
// `boards`: the board registry (registry/board_registry.h) from the command line.
#include <unistd.h>
#include <QCoreApplication>
#include <cstdio>

#include <nlohmann/json.hpp>

#include "cli_support.h"
#include "commands.h"
#include "imuwb/io/atomic_file.h"
#include "imuwb/io/calibration_json.h"
#include "imuwb/registry/board_registry.h"

namespace imuwb::cli {

namespace {
using nlohmann::json;

json summaryJson(const registry::BoardSummary& b) {
    return {{"id", b.id},
            {"first_seen_utc", b.first_seen_utc},
            {"profiles", b.profiles},
            {"last_saved_utc", b.last_saved_utc},
            {"last_passed", b.last_passed ? json(*b.last_passed) : json(nullptr)}};
}

json recordJson(const registry::ProfileRecord& r, bool with_profile) {
    json j = {
        {"id", r.id},
        {"board", r.board_id},
        {"saved_utc", r.saved_utc},
        {"bench", r.bench},
        {"passed", r.passed ? json(*r.passed) : json(nullptr)},
        {"quality", json::parse(r.quality_json)},
        {"drift_from_previous", r.drift_json.empty() ? json(nullptr) : json::parse(r.drift_json)}};
    if (with_profile) j["profile"] = json::parse(r.profile_json);
    return j;
}

const char* verdict(const std::optional<bool>& passed) {
    return !passed ? "no gate" : *passed ? "pass" : "FAIL";
}

void printDrift(const std::string& drift_json) {
    if (drift_json.empty()) {
        std::printf("    first profile of this board\n");
        return;
    }
    const json drift = json::parse(drift_json);  // items() refers to it: not a temporary
    for (const auto& [key, value] : drift.items())
        if (value.is_number())
            std::printf("    %-34s %10.4f\n", key.c_str(), value.get<double>());
        else
            std::printf("    %-34s %10s\n", key.c_str(), "n/a");
}
}  // namespace

int runBoards(const ArgList& argv) {
    const Args args(argv, {"registry", "board", "bench"}, {"json"});
    const auto& p = args.positional();
    if (p.empty()) throw UsageError("expected list, show ID, history ID or add PROFILE.json");
    const std::string& what = p[0];
    int argc = 1;
    char arg0[] = "imu-workbench-cli";
    char* qargv[] = {arg0, nullptr};
    QCoreApplication app(argc, qargv);
    QCoreApplication::setOrganizationName("imu-workbench");
    QCoreApplication::setApplicationName("imu-workbench");
    registry::RegistryLocation location;
    try {
        location = args.value("registry")
                       ? registry::RegistryLocation::parse(*args.value("registry"))
                       : registry::RegistryLocation::defaultLocation();
    } catch (const registry::RegistryError& e) {
        throw UsageError(e.what());
    }
    registry::BoardRegistry reg(location);
    const bool as_json = args.flag("json");
    if (what == "list") {
        if (p.size() != 1) throw UsageError("boards list takes no more arguments");
        const auto boards = reg.boards();
        if (as_json) {
            json j = json::array();
            for (const auto& b : boards) j.push_back(summaryJson(b));
            std::printf("%s\n", j.dump(2).c_str());
            return 0;
        }
        std::printf("%zu boards in %s\n", boards.size(), location.describe().c_str());
        for (const auto& b : boards)
            std::printf("  %-24s %4lld profiles, last %s (%s)\n", b.id.c_str(), b.profiles,
                        b.last_saved_utc.c_str(), verdict(b.last_passed));
        return 0;
    }
    if (what == "show" || what == "history") {
        if (p.size() != 2) throw UsageError("boards " + what + " ID");
        const auto board = reg.board(p[1]);
        if (!board) {
            std::fprintf(stderr, "boards: no board '%s' in %s\n", p[1].c_str(),
                         location.describe().c_str());
            return 1;
        }
        const auto history = reg.history(p[1]);
        if (what == "show") {
            if (as_json) {
                json j = summaryJson(*board);
                j["last_profile"] =
                    history.empty() ? json(nullptr) : recordJson(history.back(), true);
                std::printf("%s\n", j.dump(2).c_str());
                return 0;
            }
            std::printf("board %s: first seen %s, %lld profiles\n", board->id.c_str(),
                        board->first_seen_utc.c_str(), board->profiles);
            if (!history.empty()) {
                const auto& r = history.back();
                std::printf("  last: #%lld on %s at bench %s: %s\n  against the one before:\n",
                            r.id, r.saved_utc.c_str(), r.bench.c_str(), verdict(r.passed));
                printDrift(r.drift_json);
            }
            return 0;
        }
        if (as_json) {
            json j = json::array();
            for (const auto& r : history) j.push_back(recordJson(r, false));
            std::printf("%s\n", j.dump(2).c_str());
            return 0;
        }
        for (const auto& r : history) {
            std::printf("#%lld %s bench %s: %s\n", r.id, r.saved_utc.c_str(), r.bench.c_str(),
                        verdict(r.passed));
            printDrift(r.drift_json);
        }
        return 0;
    }
    if (what == "add") {
        if (p.size() != 2) throw UsageError("boards add PROFILE.json [--board ID] [--bench NAME]");
        const std::string text = io::readWholeFile(p[1]);
        std::string id = args.value("board", "");
        if (id.empty()) {
            const json j = json::parse(text, nullptr, false);
            if (j.is_object() && j.contains("board") && j["board"].is_string())
                id = j["board"].get<std::string>();
        }
        if (id.empty())
            throw UsageError(p[1] + " names no board: give --board ID (its serial number)");
        if (const auto why = registry::boardIdError(id)) throw UsageError("--board: " + *why);
        char host[256] = {};
        ::gethostname(host, sizeof host - 1);
        const std::string bench = args.value("bench", host);
        if (bench.size() > 64) throw UsageError("--bench: at most 64 characters");
        const registry::ProfileRecord r = reg.add(id, text, bench.empty() ? "bench" : bench);
        if (as_json) {
            std::printf("%s\n", recordJson(r, false).dump(2).c_str());
            return 0;
        }
        std::printf("saved profile #%lld of board %s in %s: %s\n", r.id, id.c_str(),
                    location.describe().c_str(), verdict(r.passed));
        printDrift(r.drift_json);
        return 0;
    }
    throw UsageError("boards " + what + ": expected list, show, history or add");
}

}  // namespace imuwb::cli
