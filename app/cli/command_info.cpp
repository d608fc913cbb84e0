// SPDX-License-Identifier: GPL-3.0-or-later
// info: what a flight log holds (topics or messages, rates, duration, the parameters of
// interest, damage).
#include <cstdio>

#include "cli_support.h"
#include "commands.h"
#include "imuwb/flightlog/flight_log_session.h"
#include "imuwb/io/session_loader.h"

namespace imuwb::cli {

namespace {

void printSession(const Session& s, const flightlog::FlightLogReport& report) {
    std::printf("  as a session: %zu samples over %.1f s%s%s\n", s.samples.size(),
                s.samples.back().t_s, s.reference.empty() ? "" : ", reference",
                s.truth.empty() ? "" : ", truth");
    for (const std::string& n : report.notes) std::printf("    %s\n", n.c_str());
}

void printStoredCalibration(const std::vector<flightlog::StoredParameter>& parameters) {
    if (parameters.empty()) return;
    std::printf("  the board's stored calibration:\n");
    for (const auto& p : parameters)
        std::printf("    %-20s %s\n", p.name.c_str(), parameterText(p.value, p.integer).c_str());
}

int dataflashInfo(const std::string& path) {
    const flightlog::DataflashLog log = flightlog::readDataflash(path);
    std::printf("%s: ArduPilot DataFlash log, %zu bytes\n", path.c_str(), log.bytes.size());
    for (const std::string& t : log.texts) std::printf("  %s\n", t.c_str());
    std::printf("  %-8s %9s %9s %9s\n", "message", "count", "instances", "rate_hz");
    for (const flightlog::DataflashMessageSummary& m : flightlog::summarise(log))
        std::printf("  %-8s %9zu %9zu %9.1f\n", m.name.c_str(), m.count, m.instances, m.rate_hz);
    std::printf(
        "  %zu parameters, %zu formats, %llu bytes skipped between messages, %llu after "
        "the last\n",
        log.parameters.size(), log.formats.size(),
        static_cast<unsigned long long>(log.garbage_bytes),
        static_cast<unsigned long long>(log.trailing_bytes));
    printStoredCalibration(flightlog::calibrationParameters(log));
    for (const auto& p : log.problems)
        std::printf("  damage at byte %zu: %s\n", p.offset, p.what.c_str());
    try {
        flightlog::FlightLogReport report;
        printSession(flightlog::dataflashSession(log, &report), report);
    } catch (const flightlog::DataflashError& e) {
        std::printf("  not usable as a session: %s\n", e.what());
    }
    return 0;
}

}  // namespace

int runInfo(const ArgList& argv) {
    const Args args(argv, {}, {});
    const std::string& path = args.onePositional("LOG.ulg or LOG.bin");
    if (io::lowerExtension(path) == ".bin") return dataflashInfo(path);
    const flightlog::UlogLog log = flightlog::readUlog(path);
    std::printf("%s: ULog version %d, %zu bytes\n", path.c_str(), log.version, log.bytes.size());
    for (const char* key : {"sys_name", "ver_hw", "ver_sw", "sys_os_name", "sys_uuid"})
        if (const auto it = log.info.find(key); it != log.info.end())
            std::printf("  %-12s %s\n", key, it->second.c_str());
    double first = INFINITY, last = -INFINITY;
    std::printf("  %-36s %5s %9s %9s\n", "topic", "multi", "messages", "rate_hz");
    for (const auto& [id, s] : log.subscriptions) {
        if (s.data.empty()) {
            std::printf("  %-36s %5d %9d %9s\n", s.name.c_str(), s.multi_id, 0, "-");
            continue;
        }
        const double t0 = static_cast<double>(log.timestamp(s.data.front())) * 1e-6;
        const double t1 = static_cast<double>(log.timestamp(s.data.back())) * 1e-6;
        first = std::min(first, t0);
        last = std::max(last, t1);
        const double rate = t1 > t0 ? static_cast<double>(s.data.size() - 1) / (t1 - t0) : 0.0;
        std::printf("  %-36s %5d %9zu %9.1f\n", s.name.c_str(), s.multi_id, s.data.size(), rate);
    }
    // The IMU's span: some topics carry absolute times, which would make a nonsense duration.
    const auto imu = log.topic("sensor_combined");
    if (!imu.empty() && imu.front()->data.size() > 1)
        std::printf("  duration %.1f s (sensor_combined)\n",
                    static_cast<double>(log.timestamp(imu.front()->data.back()) -
                                        log.timestamp(imu.front()->data.front())) *
                        1e-6);
    else if (last >= first)
        std::printf("  duration %.1f s\n", last - first);
    std::printf("  %zu parameters, %zu logged strings, %zu dropouts, %zu sync markers\n",
                log.parameters.size(), log.strings.size(), log.dropouts.size(), log.syncs);
    printStoredCalibration(flightlog::calibrationParameters(log));
    for (const auto& p : log.problems)
        std::printf("  damage at byte %zu: %s\n", p.offset, p.what.c_str());
    try {
        flightlog::FlightLogReport report;
        printSession(flightlog::ulogSession(log, &report), report);
    } catch (const flightlog::UlogError& e) {
        std::printf("  not usable as a session: %s\n", e.what());
    }
    return 0;
}

}  // namespace imuwb::cli
