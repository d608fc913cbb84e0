// SPDX-License-Identifier: GPL-3.0-or-later
// record: a serial port to NAME.raw + NAME.csv (recorder.h) through the live pipeline;
// replay: NAME.raw through the same pipeline again.
#include <QCoreApplication>
#include <QSerialPortInfo>
#include <QTimer>
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <thread>

#include <nlohmann/json.hpp>

#include "cli_support.h"
#include "commands.h"
#include "imuwb/device/calibration_echo.h"
#include "imuwb/device/link_pipeline.h"
#include "imuwb/device/raw_replay.h"
#include "imuwb/device/recorder.h"
#include "imuwb/device/serial_link.h"
#include "imuwb/io/calibration_exports.h"
#include "imuwb/io/calibration_json.h"
#include "imuwb/io/session_csv.h"

namespace imuwb::cli {

namespace {

std::atomic<bool> g_interrupted{false};
void onInterrupt(int) { g_interrupted = true; }

void printStatistics(const device::LinkStatistics& s, double seconds, bool json) {
    if (json) {
        std::printf(
            "{\"samples\": %llu, \"lost\": %llu, \"rejected_frames\": %llu, \"seconds\": %.3f, "
            "\"protocol\": \"%s\", \"bytes\": %llu, \"garbage_bytes\": %llu, "
            "\"link_frames_lost\": %llu, \"signatures_unverified\": %llu, "
            "\"signatures_verified\": %llu, \"signatures_refused\": %llu, \"source\": %s, "
            "\"outages\": %llu, \"outage_seconds\": %.3f, \"samples_flagged\": %llu, "
            "\"latency_ms_max\": %.3f}\n",
            static_cast<unsigned long long>(s.samples),
            static_cast<unsigned long long>(s.samples_lost),
            static_cast<unsigned long long>(s.rejected_frames), seconds, s.protocol.c_str(),
            static_cast<unsigned long long>(s.bytes),
            static_cast<unsigned long long>(s.garbage_bytes),
            static_cast<unsigned long long>(s.link_frames_lost),
            static_cast<unsigned long long>(s.signatures_unverified),
            static_cast<unsigned long long>(s.signatures_verified),
            static_cast<unsigned long long>(s.signatures_refused),
            nlohmann::json(s.source).dump().c_str(), static_cast<unsigned long long>(s.outages),
            s.outage_s, static_cast<unsigned long long>(s.samples_flagged), s.latency_ms_max);
        return;
    }
    std::printf(
        "%s: %llu samples in %.1f s (%.0f /s), %llu lost, %llu frames rejected, %llu garbage "
        "bytes, %llu bytes; decode latency max %.2f ms\n",
        s.protocol.empty() ? "(protocol not detected)" : s.protocol.c_str(),
        static_cast<unsigned long long>(s.samples), seconds,
        seconds > 0 ? static_cast<double>(s.samples) / seconds : 0.0,
        static_cast<unsigned long long>(s.samples_lost),
        static_cast<unsigned long long>(s.rejected_frames),
        static_cast<unsigned long long>(s.garbage_bytes), static_cast<unsigned long long>(s.bytes),
        s.latency_ms_max);
    if (!s.source.empty()) std::printf("source: %s\n", s.source.c_str());
    if (s.samples_flagged > 0)
        std::printf(
            "%llu samples look damaged (a spike in one sample, or beyond any sensor's "
            "range): this format has no checksum\n",
            static_cast<unsigned long long>(s.samples_flagged));
    if (s.outages > 0)
        std::printf("%llu disconnections, %.2f s in all (gaps in the session's timeline)\n",
                    static_cast<unsigned long long>(s.outages), s.outage_s);
}

// --protocol, --columns, --mavlink-system, --mavlink-imu as the decoder's options.
protocol::DecoderOptions decoderOptions(const Args& args) {
    protocol::DecoderOptions o;
    o.ascii_columns = args.value("columns", "");
    if (args.value("mavlink-system")) o.mavlink_system = args.integer("mavlink-system", 1, 1, 255);
    o.mavlink_imu = args.value("mavlink-imu", "");
    o.motioncal_variant = args.value("motioncal-variant", "");
    o.mavlink_key = args.value("mavlink-key", "");
    return o;
}

std::string outputName(const Args& args) {
    const auto out = args.value("o") ? args.value("o") : args.value("output");
    if (!out) throw UsageError("missing -o NAME");
    std::string name = *out;
    for (const char* ext : {".csv", ".raw"})
        if (name.size() > 4 && name.compare(name.size() - 4, 4, ext) == 0)
            name.resize(name.size() - 4);
    return name;
}

}  // namespace

int runRecord(const ArgList& argv) {
    const Args args(argv,
                    {"port", "protocol", "columns", "mavlink-system", "mavlink-imu", "mavlink-key",
                     "motioncal-variant", "baud", "data-bits", "parity", "seconds", "o", "output"},
                    {"json", "no-dtr"});
    const auto port = args.value("port");
    if (!port) throw UsageError("missing --port PATH");
    const std::string name = outputName(args);
    // 0 = until interrupted; at most a week (a QTimer's milliseconds fit an int up to 24 days).
    const double seconds = args.number("seconds", 0.0, 0.0, 7.0 * 86400.0);
    device::LinkPipeline pipeline(args.value("protocol", "auto"), decoderOptions(args));

    int argc = 1;
    char arg0[] = "imu-workbench-cli";
    char* qargv[] = {arg0, nullptr};
    QCoreApplication app(argc, qargv);
    SessionMetadata metadata = {
        {"board", "serial " + *port},
        {"source", "record port=" + *port + " protocol=" + args.value("protocol", "auto")},
        {"recorded_utc", io::utcNowIso8601()},
        {"frame", "board axes as the body (FRD if the board's are)"}};
    device::Recorder recorder(name, metadata);
    device::SerialSettings settings;
    settings.port = QString::fromStdString(*port);
    settings.baud = static_cast<qint32>(args.integer("baud", 921600, 50, 12000000));
    const long data_bits = args.integer("data-bits", 8, 5, 8);
    settings.data_bits = static_cast<QSerialPort::DataBits>(data_bits);
    const std::string parity = args.value("parity", "none");
    if (parity == "none")
        settings.parity = QSerialPort::NoParity;
    else if (parity == "even")
        settings.parity = QSerialPort::EvenParity;
    else if (parity == "odd")
        settings.parity = QSerialPort::OddParity;
    else
        throw UsageError("--parity must be none, even or odd");
    settings.dtr = !args.flag("no-dtr");
    device::SerialLinkThread link(settings);
    std::vector<device::StampedSample> decoded;
    std::optional<qint64> t0;
    bool ever_connected = false;
    std::string last_reason;
    const auto started = std::chrono::steady_clock::now();
    QObject::connect(link.link(), &device::SerialLink::bytesReceived, &app,
                     [&](const QByteArray& b, qint64 host_ns) {
                         if (!t0) t0 = host_ns;
                         const std::span bytes(reinterpret_cast<const std::uint8_t*>(b.data()),
                                               static_cast<std::size_t>(b.size()));
                         recorder.rawBytes(host_ns - *t0, bytes);
                         pipeline.feed(host_ns, bytes, decoded);
                         for (const auto& s : decoded)
                             recorder.sample(s.sample, s.reference ? &*s.reference : nullptr,
                                             s.host_s);
                         decoded.clear();
                         // Written as they arrive: a kill -9 loses at most this read, even
                         // when the timer below runs late on a busy machine.
                         recorder.flush();
                     });
    QObject::connect(link.link(), &device::SerialLink::stateChanged, &app,
                     [&](bool connected, const QString& reason) {
                         recorder.flush();
                         ever_connected = ever_connected || connected;
                         pipeline.linkState(connected, device::LinkPipeline::nowNs());
                         if (!connected) last_reason = reason.toStdString();
                         std::fprintf(stderr, "%s%s%s\n",
                                      connected ? "connected to " : "disconnected: ",
                                      connected ? port->c_str() : "",
                                      connected ? "" : reason.toStdString().c_str());
                     });
    QTimer flush;
    QObject::connect(&flush, &QTimer::timeout, &app, [&] {
        recorder.flush();
        if (g_interrupted) app.quit();
    });
    flush.start(50);  // at most 100 ms lost after a kill -9 (recorder.h)
    if (seconds > 0.0)
        QTimer::singleShot(static_cast<int>(seconds * 1000.0), &app, &QCoreApplication::quit);
    std::signal(SIGINT, onInterrupt);
    std::signal(SIGTERM, onInterrupt);
    link.start();
    app.exec();
    pipeline.finish(decoded);  // what the decoder held for the reference after it
    for (const auto& s : decoded)
        recorder.sample(s.sample, s.reference ? &*s.reference : nullptr, s.host_s);
    recorder.close();
    const double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    const device::LinkStatistics stats = pipeline.statistics();
    printStatistics(stats, elapsed, args.flag("json"));
    if (!ever_connected) {
        std::fprintf(stderr, "record: never connected to %s%s%s\n", port->c_str(),
                     last_reason.empty() ? "" : ": ", last_reason.c_str());
        return 1;
    }
    if (stats.samples == 0) {
        // What the decoder saw says why (e.g. every frame refused for its signature).
        const std::string seen = stats.source.empty() ? "" : "; " + stats.source;
        std::fprintf(stderr, "record: %s: no sample decoded from %llu bytes (%s%s)\n",
                     port->c_str(), static_cast<unsigned long long>(stats.bytes),
                     stats.protocol.empty() ? "no known protocol detected"
                                            : ("protocol " + stats.protocol).c_str(),
                     seen.c_str());
        return 1;
    }
    if (!args.flag("json"))
        std::printf("wrote %s and %s\n", recorder.rawPath().c_str(), recorder.csvPath().c_str());
    return 0;
}

// The serial ports the system lists (pseudo-terminals are not listed: give their path).
int runPorts(const ArgList& argv) {
    const Args args(argv, {}, {});
    const auto ports = QSerialPortInfo::availablePorts();
    if (ports.isEmpty()) std::printf("no serial ports listed (a pseudo-terminal works by path)\n");
    for (const QSerialPortInfo& p : ports)
        std::printf("%-20s %s %s%s\n", p.systemLocation().toStdString().c_str(),
                    p.description().toStdString().c_str(), p.manufacturer().toStdString().c_str(),
                    p.hasVendorIdentifier() ? QString(" [%1:%2]")
                                                  .arg(p.vendorIdentifier(), 4, 16, QChar('0'))
                                                  .arg(p.productIdentifier(), 4, 16, QChar('0'))
                                                  .toStdString()
                                                  .c_str()
                                            : "");
    return 0;
}

int runReplay(const ArgList& argv) {
    const Args args(argv,
                    {"protocol", "columns", "mavlink-system", "mavlink-imu", "mavlink-key",
                     "motioncal-variant", "speed", "o", "output"},
                    {"json"});
    std::string input = args.onePositional("NAME");
    if (!std::filesystem::exists(input) && std::filesystem::exists(input + ".raw")) input += ".raw";
    const std::string speed = args.value("speed", "max");
    double factor = 0.0;  // 0: as fast as possible
    if (speed != "max") {
        factor = args.number("speed", 1.0, 1e-3, 1e6);
    }
    const device::RawRecording raw = device::readRawRecording(input);
    device::LinkPipeline pipeline(args.value("protocol", "auto"), decoderOptions(args), false);
    const auto start = std::chrono::steady_clock::now();
    Session session = device::decodeRawRecording(raw, pipeline, [&](std::int64_t host_ns) {
        if (factor > 0.0)
            std::this_thread::sleep_until(
                start + std::chrono::nanoseconds(static_cast<std::int64_t>(host_ns / factor)));
    });
    session.setMetadata("source", "replay of " + input);
    const double seconds = raw.records.empty() ? 0.0 : raw.records.back().host_ns * 1e-9;
    if (raw.truncated_tail_bytes > 0)
        std::fprintf(stderr,
                     "%s: the last %zu bytes are a cut-off record (a recorder killed "
                     "mid-write) and were not replayed\n",
                     input.c_str(), raw.truncated_tail_bytes);
    const auto out = args.output({input});
    if (out) {
        if (session.samples.empty()) throw std::runtime_error(input + ": no samples decoded");
        io::writeSessionCsv(session, *out);
    }
    printStatistics(pipeline.statistics(), seconds, args.flag("json"));
    if (out && !args.flag("json")) std::printf("wrote %s\n", out->c_str());
    return 0;
}

}  // namespace imuwb::cli

namespace imuwb::cli {

// Sends a profile's magnetometer calibration as MotionCal's packet and checks the board's
// Cal1:/Cal2: echo against what was sent.
int runSendCalibration(const ArgList& argv) {
    const Args args(argv, {"port", "baud", "timeout"}, {});
    const auto port = args.value("port");
    if (!port) throw UsageError("missing --port PATH");
    const calib::CalibrationProfile profile =
        io::readCalibrationProfile(args.onePositional("PROFILE.json"));
    device::CalibrationEchoCheck check(profile);
    int argc = 1;
    char arg0[] = "imu-workbench-cli";
    char* qargv[] = {arg0, nullptr};
    QCoreApplication app(argc, qargv);
    device::SerialSettings settings;
    settings.port = QString::fromStdString(*port);
    settings.baud = static_cast<qint32>(args.integer("baud", 115200, 50, 12000000));
    device::SerialLinkThread link(settings);
    device::LinkPipeline pipeline("motioncal");
    std::vector<device::StampedSample> ignored;
    std::string result = "no Cal1:/Cal2: echo from the board";
    int code = 1;
    QObject::connect(
        link.link(), &device::SerialLink::stateChanged, &app,
        [&](bool connected, const QString& reason) {
            if (!connected) {
                std::fprintf(stderr, "%s\n", reason.toStdString().c_str());
                return;
            }
            QMetaObject::invokeMethod(
                link.link(), "send", Qt::QueuedConnection,
                Q_ARG(QByteArray, QByteArray(reinterpret_cast<const char*>(check.packet().data()),
                                             static_cast<qsizetype>(check.packet().size()))));
        });
    QObject::connect(link.link(), &device::SerialLink::bytesReceived, &app,
                     [&](const QByteArray& b, qint64 host_ns) {
                         pipeline.feed(host_ns,
                                       std::span(reinterpret_cast<const std::uint8_t*>(b.data()),
                                                 static_cast<std::size_t>(b.size())),
                                       ignored);
                         ignored.clear();
                         for (const std::string& m : pipeline.takeMessages()) {
                             const auto why = check.feed(m);
                             if (!why) continue;
                             result = why->empty() ? "the board echoed the calibration: verified"
                                                   : "the echo does not match: " + *why;
                             code = why->empty() ? 0 : 1;
                             app.quit();
                         }
                     });
    QTimer::singleShot(static_cast<int>(args.number("timeout", 5.0, 0.1, 600.0) * 1000.0), &app,
                       &QCoreApplication::quit);
    link.start();
    app.exec();
    std::printf("%s\n", result.c_str());
    return code;
}

}  // namespace imuwb::cli
