// SPDX-License-Identifier: GPL-3.0-or-later
// imu-workbench-cli: git-style subcommands over the workbench's libraries.
#include <cstdio>
#include <cstring>
#include <exception>

#include "cli_support.h"
#include "commands.h"

namespace {

using imuwb::cli::Command;

const Command kCommands[] = {
    {"simulate", "make a simulated session with truth",
     "simulate --scenario NAME [--rate HZ] [--duration S] [--seed N] [--sensor "
     "ideal|calibrated|raw]"
     " [--gyro-bias DEG_PER_S (0..100)] [--board-rotation SPEC (the sensor mounted so)]"
     " [--temperature FROM:TO (deg C, -40..125)] [--quantise] -o FILE.csv",
     imuwb::cli::runSimulate, imuwb::cli::simulateDetails},
    {"estimate", "run a filter over a session and write the attitude",
     "estimate INPUT [--filter paper|paper-naive|robust|gyro] [--board-rotation SPEC]"
     " [--calibration FILE.json"
     " [--gyro-noise-from-profile]] [--set NAME=VALUE,...] -o OUT.csv",
     imuwb::cli::runEstimate},
    {"evaluate", "score filters against a session's truth or reference (BROAD definitions)",
     "evaluate INPUT [--filter NAME[,NAME...]|all] [--board-rotation SPEC]"
     " [--reference auto|truth|reference|autopilot]"
     " [--align-reference auto|SECONDS] [--calibration FILE.json [--gyro-noise-from-profile]]"
     " [--set NAME=VALUE,...] [--from SECONDS] [--to SECONDS] [--json]"
     "   (scores the samples with --from <= t <= --to, t from the session's start, --from >= 0,"
     " --to > --from; scored against the truth, a log's own reference is the row 'autopilot';"
     " against a reference, the gyro alone is the row 'gyro'; without a usable magnetometer the"
     " filters run in 6D and the heading is scored from the reference's at the first scored"
     " sample)",
     imuwb::cli::runEvaluate},
    {"bench", "filter throughput in samples per second on one core",
     "bench [--filter NAME[,NAME...]] [--set NAME=VALUE[,...]] [--seconds S] [--repeats N] "
     "[--json]",
     imuwb::cli::runBench},
    {"calibrate", "fit a calibration profile (magnetometer, accelerometer, gyro) with Ceres",
     "calibrate mag|accel|gyro|all|thermal INPUT -o PROFILE.json [--calibration BASE.json] "
     "[--board NAME]"
     " [--board-rotation none|px4:0..47|ardupilot:0..41|rpy:R,P,Y|matrix:9 NUMBERS]"
     " [--json]   (BASE: start from this profile, its accelerometer corrects the directions for the"
     " magnetometer alignment and the gyro scale; exit 1: refused, 3: fitted but failed the "
     "quality gate)",
     imuwb::cli::runCalibrate},
    {"compare", "how profile A differs from profile B (the reference), in user units",
     "compare A.json B.json [--dip-deg D] [--max-tilt-deg T] [--json]", imuwb::cli::runCompare},
    {"align", "clock, mounting and heading of a reference device recorded beside the board",
     "align SESSION_FOLDER | BOARD REFERENCE [--filter NAME|recorded] [--store (into the "
     "session's manifest)] [--json]",
     imuwb::cli::runAlign},
    {"boards", "the board registry: every board calibrated, its profiles and their drift",
     "boards list | show ID | history ID | add PROFILE.json [--board ID (1..64 of A-Z a-z 0-9 . _ "
     "- :)]"
     " [--bench NAME] [--registry PATH.sqlite|sqlite:PATH|postgresql://USER[:PW]@HOST[:PORT]/DB]"
     " [--json]   (default registry: boards.sqlite in the application data folder)",
     imuwb::cli::runBoards},
    {"board", "the simulated board: a simulated session streamed in real time over a pty",
     "board [--pty | --port PATH] [--link PATH]"
     " [--protocol native|ascii|motioncal|mavlink|vectornav|xsens|ximu3]"
     " [--scenario NAME] [--sensor ideal|calibrated|raw] [--rate HZ] [--baud N] [--corrupt P]"
     " [--drop P] [--disconnect-after S] [--duration S] [--seed N] [--speed F] [--no-reference]"
     " [--mavlink-key 64-HEX-DIGITS (sign the frames)] [--serial-number 1-16-HEX-DIGITS"
     " (mavlink, vectornav, ximu3: the board's identity)] [--autopilot generic|ardupilot|px4"
     " (mavlink: the HEARTBEAT's autopilot; an autopilot streams corrected readings)]"
     " [--wait-for-reader]"
     " [--boot-s 0..60 (motioncal: input lost while it boots)]"
     " [--print-calibration-every 0..3600 S (motioncal: Cal1:/Cal2: of what it stored)]"
     " [--timeline (print what plays when; SIGUSR1 skips to the next part)]"
     " [--reference-device vectornav|xsens|ximu3|mavlink|native (a second pty, on the second"
     " line)"
     " [--reference-rate HZ] [--reference-offset -100..100 S] [--reference-drift-ppm"
     " -1000..1000] [--reference-latency-ms 0..1000] [--reference-noise RAD/S]"
     " [--reference-mounting ROTATION] [--reference-heading-deg -180..180]]"
     "   (prints the port's path on the first line of stdout)",
     imuwb::cli::runBoard},
    {"record", "record serial ports: raw bytes and the decoded sessions, crash-safe",
     "record --port [NAME=]PATH [--port NAME=PATH ... [--reference NAME]] [--devices FILE.json]"
     " [--protocol auto|native|ascii|motioncal|mavlink|vectornav|xsens|ximu3]"
     " [--columns MAPPING]"
     " [--mavlink-system 1..255] [--mavlink-imu HIGHRES_IMU|SCALED_IMU|RAW_IMU|SCALED_IMU2]"
     " [--mavlink-key 64-HEX-DIGITS] [--motioncal-variant nxp|adafruit] [--ximu3-earth nwu|enu|ned]"
     " [--baud 50..12000000] [--data-bits 5..8] [--parity none|even|odd] [--no-dtr]"
     " [--seconds 0..604800 (0: until interrupted)] -o NAME [--json]"
     "   (one port: writes NAME.raw and NAME.csv; several, or NAME=PATH: the folder NAME with one"
     " recording per device and manifest.json, a reference aligned with its board at the end;"
     " exit 1 when a device never connected or decoded nothing)",
     imuwb::cli::runRecord},
    {"info",
     "what a PX4 ULog or ArduPilot DataFlash log holds: topics, rates, duration, stored "
     "calibration, damage",
     "info LOG.ulg|LOG.bin", imuwb::cli::runInfo},
    {"ports", "the serial ports the system lists", "ports", imuwb::cli::runPorts},
    {"replay", "a raw recording through the same decoders and pipeline",
     "replay NAME[.raw] | SESSION_FOLDER [--speed 0.001..1e6|max (a folder: max)] [--protocol ...] "
     "[--columns MAPPING]"
     " [--mavlink-system 1..255] [--mavlink-imu NAME] [--mavlink-key 64-HEX-DIGITS]"
     " [--motioncal-variant nxp|adafruit] [--ximu3-earth nwu|enu|ned] [-o SESSION.csv | -o FOLDER]"
     " [--json]",
     imuwb::cli::runReplay},
    {"send-calibration",
     "send a profile's magnetometer calibration to a MotionCal-compatible board, verify the echo",
     "send-calibration --port PATH PROFILE.json [--baud N] [--no-dtr] [--timeout 0.1..600 S] "
     "[--accept-failed]   (the packet again every second until the Cal1:/Cal2: echo matches)",
     imuwb::cli::runSendCalibration},
    {"export",
     "a profile as a firmware C header, ArduPilot or PX4 parameters or MotionCal's packet",
     "export PROFILE.json --format c-header|ardupilot|px4|motioncal [--accept-failed] -o FILE",
     imuwb::cli::runExport},
    {"convert", "convert any supported input into a session CSV",
     "convert INPUT [--columns auto|MAPPING [--rate 0.1..100000 HZ]] -o SESSION.csv   (--columns: "
     "another tool's text log, its columns from a header of names or a mapping such as "
     "t=0@ms;acc=1,2,3@g;gyro=4,5,6@deg/s;mag=7,8,9@uT; --rate: a log without a time column)",
     imuwb::cli::runConvert},
    {"demo", "simulate the paper's experiments and compare the filters",
     "demo [--output DIR] [--seed N]", imuwb::cli::runDemo},
};

int printUsage(const Command& c) {
    std::printf("usage: imu-workbench-cli %s\n  %s\n", c.usage, c.summary);
    if (c.details) std::printf("  %s\n", c.details().c_str());
    return 0;
}

void printHelp(std::FILE* out) {
    std::fprintf(out, "usage: imu-workbench-cli <command> [options]\n\ncommands:\n");
    for (const Command& c : kCommands) std::fprintf(out, "  %-10s %s\n", c.name, c.summary);
    std::fprintf(out, "\n'imu-workbench-cli help <command>' shows a command's options.\n");
}

}  // namespace

int main(int argc, char** argv) {
    if (argc < 2 || !std::strcmp(argv[1], "help") || !std::strcmp(argv[1], "--help") ||
        !std::strcmp(argv[1], "-h")) {
        if (argc >= 3) {
            for (const Command& c : kCommands)
                if (!std::strcmp(argv[2], c.name)) return printUsage(c);
        }
        printHelp(argc < 2 ? stderr : stdout);
        return argc < 2 ? 2 : 0;
    }
    for (const Command& c : kCommands) {
        if (std::strcmp(argv[1], c.name) != 0) continue;
        for (int i = 2; i < argc; ++i)
            if (!std::strcmp(argv[i], "--help") || !std::strcmp(argv[i], "-h"))
                return printUsage(c);
        try {
            return c.run(imuwb::cli::ArgList(argv + 2, argv + argc));
        } catch (const imuwb::cli::UsageError& e) {
            std::fprintf(stderr, "imu-workbench-cli %s: %s\nusage: imu-workbench-cli %s\n", c.name,
                         e.what(), c.usage);
            return 2;
        } catch (const std::exception& e) {
            std::fprintf(stderr, "imu-workbench-cli %s: %s\n", c.name, e.what());
            return 1;
        }
    }
    std::fprintf(stderr, "imu-workbench-cli: unknown command '%s'\n\n", argv[1]);
    printHelp(stderr);
    return 2;
}
