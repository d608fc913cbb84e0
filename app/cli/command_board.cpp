// SPDX-License-Identifier: GPL-3.0-or-later
// The simulated board: a simulated session streamed in real time over a pseudo-terminal (or
// a given port) in any of the wire formats, throttled to the baud rate, with fault injection.
#include <fcntl.h>
#include <poll.h>
#include <pty.h>
#include <termios.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <numbers>
#include <random>
#include <thread>

#include "cli_support.h"
#include "commands.h"
#include "imuwb/calib/board_rotation.h"
#include "imuwb/device/demo_board.h"
#include "imuwb/io/calibration_exports.h"
#include "imuwb/protocol/encoder.h"
#include "imuwb/sim/simulator.h"
#include "imuwb/sim/trajectory.h"
#include "simulated_reference.h"

namespace imuwb::cli {

namespace {

std::atomic<bool> g_stop{false};
// SIGUSR1: jump to the next part of the scenario (the GUI's "Skip to next part").
std::atomic<bool> g_skip{false};

void onSignal(int) { g_stop = true; }
void onSkip(int) { g_skip = true; }

// The sample index the next part starts at, from index `now` of a loop of `n` samples: the
// first part beginning after now, else the first part of the next loop.
std::size_t nextPartIndex(const std::vector<sim::ScenarioPart>& parts, std::size_t now,
                          std::size_t n, double rate_hz) {
    for (const sim::ScenarioPart& p : parts) {
        const auto begin = static_cast<std::size_t>(std::llround(p.begin_s * rate_hz));
        if (begin > now && begin < n) return begin;
    }
    return parts.empty() ? 0
                         : std::min<std::size_t>(n - 1, static_cast<std::size_t>(std::llround(
                                                            parts.front().begin_s * rate_hz)));
}

// A MotionCal-compatible board's stored calibration, as its Cal1:/Cal2: lines print it
// (serial-formats.md); a board that has none prints zero offsets and the identity.
std::string calibrationEcho(const protocol::MotionCalValues& v) {
    char line[512];
    std::snprintf(line, sizeof line,
                  "Cal1:0.000,0.000,0.000,0.000,0.000,0.000,%.3f,%.3f,%.3f,%.3f\r\n"
                  "Cal2:%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f\r\n",
                  v.hard_iron_uT.x(), v.hard_iron_uT.y(), v.hard_iron_uT.z(), v.field_uT,
                  v.soft_iron(0, 0), v.soft_iron(0, 1), v.soft_iron(0, 2), v.soft_iron(1, 0),
                  v.soft_iron(1, 1), v.soft_iron(1, 2), v.soft_iron(2, 0), v.soft_iron(2, 1),
                  v.soft_iron(2, 2));
    return line;
}

// A valid calibration packet in `rx`, taken out of it; none while it holds no whole one.
std::optional<protocol::MotionCalValues> takeCalibrationPacket(std::vector<std::uint8_t>& rx) {
    for (std::size_t i = 0; i + 1 < rx.size(); ++i) {
        if (rx[i] != 117 || rx[i + 1] != 84) continue;
        if (rx.size() - i < protocol::kMotionCalPacketBytes) {
            rx.erase(rx.begin(), rx.begin() + static_cast<std::ptrdiff_t>(i));
            return std::nullopt;
        }
        const auto v = protocol::decodeMotionCalPacket(
            std::span(rx).subspan(i, protocol::kMotionCalPacketBytes));
        if (!v) continue;
        rx.erase(rx.begin(),
                 rx.begin() + static_cast<std::ptrdiff_t>(i + protocol::kMotionCalPacketBytes));
        return v;
    }
    if (rx.size() > 4096) rx.clear();
    return std::nullopt;
}

void makeRaw(int fd, long baud) {
    termios t{};
    if (tcgetattr(fd, &t) != 0) return;  // not a terminal: nothing to set
    cfmakeraw(&t);
    const speed_t speed = baud >= 921600   ? B921600
                          : baud >= 460800 ? B460800
                          : baud >= 230400 ? B230400
                          : baud >= 115200 ? B115200
                                           : B57600;
    cfsetispeed(&t, speed);
    cfsetospeed(&t, speed);
    tcsetattr(fd, TCSANOW, &t);
}

}  // namespace

int runBoard(const ArgList& argv) {
    const Args args(argv,
                    {"port",
                     "link",
                     "protocol",
                     "scenario",
                     "sensor",
                     "rate",
                     "baud",
                     "corrupt",
                     "drop",
                     "disconnect-after",
                     "duration",
                     "seed",
                     "speed",
                     "mavlink-key",
                     "reference-device",
                     "reference-rate",
                     "reference-offset",
                     "reference-drift-ppm",
                     "reference-latency-ms",
                     "reference-noise",
                     "reference-mounting",
                     "reference-heading-deg",
                     "serial-number",
                     "autopilot",
                     "boot-s",
                     "print-calibration-every"},
                    {"pty", "no-reference", "wait-for-reader", "timeline"});
    const std::string protocol = args.value("protocol", "native");
    const double rate =
        args.number("rate", 100.0, device::kBoardMinRate_hz, device::kBoardMaxRate_hz);
    const long baud = args.integer("baud", 921600, 1200, 12000000);
    const double corrupt = args.number("corrupt", 0.0, 0.0, 1.0);
    const double drop = args.number("drop", 0.0, 0.0, 1.0);
    const double disconnect_after = args.number("disconnect-after", 0.0, 0.0, 86400.0);
    const double duration = args.number("duration", 0.0, 0.0, 7.0 * 86400.0);  // 0 = forever
    // Faster than real time, for tests of what takes minutes on a bench (the wizard); the
    // samples keep their board times, so only formats with a board clock stay exact.
    const double speed = args.number("speed", 1.0, device::kBoardMinSpeed, device::kBoardMaxSpeed);
    std::optional<protocol::mavlink::SigningKey> key;
    if (const auto hex = args.value("mavlink-key")) {
        key = protocol::mavlink::parseSigningKey(*hex);
        if (!key || protocol != "mavlink")
            throw UsageError(
                "--mavlink-key takes 64 hex digits (the 32-byte key) and needs "
                "--protocol mavlink");
    }
    // An Arduino that resets when its port opens spends this long in its bootloader: what it is
    // sent meanwhile is lost. And PJRC's sketch prints its stored calibration every so often,
    // not only when it takes a packet (0: only then).
    const double boot_s = args.number("boot-s", 0.0, 0.0, 60.0);
    const double print_calibration_every_s =
        args.number("print-calibration-every", 0.0, 0.0, 3600.0);
    if ((boot_s > 0.0 || print_calibration_every_s > 0.0) && protocol != "motioncal")
        throw UsageError("--boot-s and --print-calibration-every need --protocol motioncal");
    const std::string serial_number = args.value("serial-number", "");
    if (args.value("serial-number")) {
        const bool hex =
            !serial_number.empty() && serial_number.size() <= 16 &&
            serial_number.find_first_not_of("0123456789abcdefABCDEF") == std::string::npos;
        if (!hex)
            throw UsageError("--serial-number: 1 to 16 hex digits, not '" + serial_number + "'");
        if (protocol != "mavlink" && protocol != "vectornav" && protocol != "ximu3")
            throw UsageError("--serial-number: --protocol " + protocol +
                             " carries no serial number (mavlink, vectornav and ximu3 do)");
    }
    // The HEARTBEAT's MAV_AUTOPILOT: an autopilot's stream is corrected by its stored
    // calibration (Decoder::readingsCorrectedBy), the simulated board's own is raw.
    std::uint8_t autopilot = protocol::mavlink::kAutopilotGeneric;
    if (const auto name = args.value("autopilot")) {
        if (protocol != "mavlink") throw UsageError("--autopilot needs --protocol mavlink");
        if (*name == "ardupilot")
            autopilot = protocol::mavlink::kAutopilotArduPilot;
        else if (*name == "px4")
            autopilot = protocol::mavlink::kAutopilotPx4;
        else if (*name != "generic")
            throw UsageError("--autopilot: generic, ardupilot or px4, not '" + *name + "'");
    }
    // Fails early for an unknown format.
    (void)protocol::encodeSample(protocol, protocol::WireSample{});

    sim::SimulationSpec spec;
    spec.scenario = args.value("scenario", "tumble");
    spec.sensor_profile = args.value("sensor", "calibrated");
    spec.rate_hz = rate;
    spec.seed = static_cast<unsigned long>(args.integer("seed", 1));
    const sim::SimulatedSession sim = sim::simulate(spec);
    const std::vector<ImuSample>& samples = sim.session.samples;

    std::unique_ptr<SimulatedReference> reference_device;
    if (const auto device = args.value("reference-device")) {
        SimulatedReferenceSpec r;
        r.protocol = *device;
        if (r.protocol != "vectornav" && r.protocol != "xsens" && r.protocol != "ximu3" &&
            r.protocol != "mavlink" && r.protocol != "native")
            throw UsageError("--reference-device " + r.protocol +
                             ": one of vectornav, xsens, ximu3, mavlink, native");
        // VectorNav ASCII carries no clock: the reader times its samples by their arrival, and
        // a board played faster than real time has a clock that runs away from that.
        if (r.protocol == "vectornav" && speed != 1.0)
            throw UsageError(
                "--reference-device vectornav needs --speed 1 (its ASCII output "
                "carries no clock, so its samples are timed by their arrival; "
                "xsens, ximu3, mavlink and native carry one)");
        r.rate_hz = args.number("reference-rate", 100.0, 1.0, 1000.0);
        r.offset_s = args.number("reference-offset", 0.25, -100.0, 100.0);
        r.drift = 1e-6 * args.number("reference-drift-ppm", 50.0, -1000.0, 1000.0);
        r.latency_s = 1e-3 * args.number("reference-latency-ms", 5.0, 0.0, 1000.0);
        r.gyro_noise_radps = args.number("reference-noise", 0.002, 0.0, 1.0);
        r.heading_offset_rad =
            args.number("reference-heading-deg", 5.0, -180.0, 180.0) * std::numbers::pi / 180.0;
        try {
            r.reference_to_board =
                Quat(calib::parseBoardRotation(args.value("reference-mounting", "rpy:3,-2,10"))
                         .sensor_to_body);
        } catch (const std::invalid_argument& e) {
            throw UsageError(std::string("--reference-mounting: ") + e.what());
        }
        r.seed = spec.seed;
        reference_device =
            std::make_unique<SimulatedReference>(r, sim::makeTrajectory(spec.scenario, spec.seed),
                                                 static_cast<double>(samples.size()) / rate);
    }

    int fd = -1;
    std::string path;
    if (const auto port = args.value("port")) {
        fd = ::open(port->c_str(), O_WRONLY | O_NOCTTY | O_NONBLOCK);
        if (fd < 0) throw std::runtime_error(*port + ": " + std::strerror(errno));
        path = *port;
    } else {
        int slave = -1;
        char name[256] = {};
        if (openpty(&fd, &slave, name, nullptr, nullptr) != 0)
            throw std::runtime_error(std::string("openpty: ") + std::strerror(errno));
        makeRaw(slave, baud);
        ::close(slave);  // the reader opens it by name
        path = name;
        fcntl(fd, F_SETFL, fcntl(fd, F_GETFL) | O_NONBLOCK);
    }
    makeRaw(fd, baud);
    const auto link = args.value("link");
    if (link) {
        std::error_code ec;
        std::filesystem::remove(*link, ec);
        std::filesystem::create_symlink(path, *link);
    }
    std::printf("%s\n", path.c_str());
    // The reference device's own pty, on the second line.
    int reference_fd = -1;
    if (reference_device) {
        int slave = -1;
        char name[256] = {};
        if (openpty(&reference_fd, &slave, name, nullptr, nullptr) != 0)
            throw std::runtime_error(std::string("openpty: ") + std::strerror(errno));
        makeRaw(slave, baud);
        ::close(slave);
        makeRaw(reference_fd, baud);
        fcntl(reference_fd, F_SETFL, fcntl(reference_fd, F_GETFL) | O_NONBLOCK);
        std::printf("%s\n", name);
    }
    std::fflush(stdout);
    std::signal(SIGINT, onSignal);
    std::signal(SIGTERM, onSignal);
    std::signal(SIGPIPE, SIG_IGN);
    std::signal(SIGUSR1, onSkip);
    // --timeline: what plays when, on stdout after the path (demo_board.h reads it): the
    // parts, the loop's length, and an "at BOARD_S SCENARIO_S" line at the start, at each
    // loop and after each skip, from which a reader knows the scenario time of any sample.
    const bool timeline = args.flag("timeline");
    const std::vector<sim::ScenarioPart> parts =
        sim::makeTrajectory(spec.scenario, spec.seed)->parts();
    const double loop_s = static_cast<double>(samples.size()) / rate;
    auto announce = [&](double board_s, std::size_t index) {
        if (!timeline) return;
        std::printf("at %.6f %.6f\n", board_s, static_cast<double>(index) / rate);
        std::fflush(stdout);
    };
    if (timeline) {
        std::printf("scenario %s speed %g loop %.6f parts %zu\n", spec.scenario.c_str(), speed,
                    loop_s, parts.size());
        for (const sim::ScenarioPart& p : parts)
            std::printf("part %s %.6f %.6f\n",
                        p.scenario.empty() ? spec.scenario.c_str() : p.scenario.c_str(), p.begin_s,
                        p.end_s);
        std::fflush(stdout);
    }

    if (args.flag("wait-for-reader") && !args.value("port")) {
        // Linux reports POLLHUP on the master while no one has the slave open. poll() returns
        // at once with it, so the wait is a sleep: the loop used to run its 1000 tries in a
        // millisecond and the board played to nobody (the first second of a recording lost).
        // With a reference device, both readers are waited for: the two are recorded together.
        auto unread = [](int master) {
            pollfd p{master, POLLIN, 0};
            return ::poll(&p, 1, 0) >= 0 && (p.revents & POLLHUP);
        };
        while (!g_stop && (unread(fd) || (reference_fd >= 0 && unread(reference_fd))))
            std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    std::mt19937_64 rng(spec.seed * 7919 + 3);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    std::uniform_int_distribution<int> flip(1, 255);
    const auto start = std::chrono::steady_clock::now();
    double byte_time = 0.0;  // when the line is free again [s]
    std::uint64_t frames = 0, dropped = 0, corrupted = 0, bytes_written = 0, bytes_discarded = 0;
    std::uint64_t intact_written = 0;  // frames sent whole and unharmed
    const bool reference = !args.flag("no-reference");
    std::vector<std::uint8_t> rx;
    protocol::MotionCalValues stored;  // none yet: zero offsets, the identity
    double next_calibration_print_s = print_calibration_every_s;
    // A skip moves the scenario, not the board's clock: its time and sequence go on, so a
    // reader sees a sudden turn, never lost samples.
    std::uint64_t skipped = 0;
    for (std::uint64_t k = 0; !g_stop; ++k) {
        const double t = static_cast<double>(k) / rate;
        if (duration > 0.0 && t > duration) break;
        if (disconnect_after > 0.0 && t >= disconnect_after) break;
        std::size_t i = (k + skipped) % samples.size();
        if (g_skip.exchange(false)) {
            const std::size_t to = nextPartIndex(parts, i, samples.size(), rate);
            skipped += (to + samples.size() - i) % samples.size();
            i = to;
            announce(t, i);
        } else if (i == 0) {
            announce(t, i);
        }
        protocol::WireSample w;
        w.sample = samples[i];
        w.sample.t_s = t;
        w.sequence = static_cast<std::uint32_t>(k);
        if (reference && !sim.session.truth.empty()) w.reference = sim.session.truth[i];
        w.mavlink_key = key;
        w.serial_number = serial_number;
        w.mavlink_autopilot = autopilot;
        std::vector<std::uint8_t> bytes = protocol::encodeSample(protocol, w);
        ++frames;
        if (protocol == "motioncal") {
            std::uint8_t in[256];
            for (ssize_t n; (n = ::read(fd, in, sizeof in)) > 0;)
                if (t >= boot_s) rx.insert(rx.end(), in, in + n);
            std::string echo;
            if (const auto v = takeCalibrationPacket(rx)) {
                stored = *v;
                echo = calibrationEcho(stored);
            } else if (print_calibration_every_s > 0.0 && t >= next_calibration_print_s) {
                echo = calibrationEcho(stored);
                next_calibration_print_s = t + print_calibration_every_s;
            }
            bytes.insert(bytes.begin(), echo.begin(), echo.end());
        }
        // Real time, and no faster than the baud rate allows (10 bits per byte); a dropped frame
        // takes its slot too (with --drop 1 the board sleeps, it does not spin).
        const double send_at = std::max(t / speed, byte_time);
        std::this_thread::sleep_until(start + std::chrono::duration<double>(send_at));
        if (drop > 0.0 && u(rng) < drop) {
            ++dropped;
            continue;
        }
        bool intact = true;
        for (auto& b : bytes)
            if (corrupt > 0.0 && u(rng) < corrupt) {
                b = static_cast<std::uint8_t>(b ^ flip(rng));
                ++corrupted;
                intact = false;
            }
        byte_time = send_at + static_cast<double>(bytes.size()) * 10.0 / static_cast<double>(baud);
        std::size_t off = 0;
        while (off < bytes.size()) {
            const ssize_t n = ::write(fd, bytes.data() + off, bytes.size() - off);
            if (n > 0) {
                off += static_cast<std::size_t>(n);
                continue;
            }
            if (n < 0 && errno == EINTR) continue;
            // Nobody reads (the buffer is full) or the line is gone: the board keeps sampling
            // and these bytes are lost, as on a real UART.
            bytes_discarded += bytes.size() - off;
            break;
        }
        bytes_written += off;
        intact_written += intact && off == bytes.size();
        if (reference_device) {
            // What the reference has sent by now; nobody reading it loses it, as on a UART.
            const std::vector<std::uint8_t> ref = reference_device->framesUntil(t);
            std::size_t at = 0;
            while (at < ref.size()) {
                const ssize_t n = ::write(reference_fd, ref.data() + at, ref.size() - at);
                if (n > 0)
                    at += static_cast<std::size_t>(n);
                else if (!(n < 0 && errno == EINTR))
                    break;
            }
        }
    }
    ::close(fd);
    if (reference_fd >= 0) ::close(reference_fd);
    if (link) {
        std::error_code ec;
        std::filesystem::remove(*link, ec);
    }
    std::fprintf(stderr,
                 "board: %llu frames, %llu dropped, %llu bytes corrupted, %llu frames sent intact, "
                 "%llu bytes written, %llu discarded (no reader)\n",
                 static_cast<unsigned long long>(frames), static_cast<unsigned long long>(dropped),
                 static_cast<unsigned long long>(corrupted),
                 static_cast<unsigned long long>(intact_written),
                 static_cast<unsigned long long>(bytes_written),
                 static_cast<unsigned long long>(bytes_discarded));
    return 0;
}

}  // namespace imuwb::cli
