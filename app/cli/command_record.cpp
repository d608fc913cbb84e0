// SPDX-License-Identifier: GPL-3.0-or-later
// record: a serial port to NAME.raw + NAME.csv (recorder.h) through the live pipeline;
// replay: NAME.raw through the same pipeline again.
#include <QCoreApplication>
#include <QFileInfo>
#include <QSerialPortInfo>
#include <QTimer>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <thread>

#include <nlohmann/json.hpp>

#include "cli_support.h"
#include "commands.h"
#include "device_recording.h"
#include "imuwb/device/link_pipeline.h"
#include "imuwb/device/live_session.h"
#include "imuwb/device/raw_replay.h"
#include "imuwb/device/recorder.h"
#include "imuwb/device/serial_link.h"
#include "imuwb/evaluation.h"
#include "imuwb/filter_factory.h"
#include "imuwb/io/atomic_file.h"
#include "imuwb/io/calibration_exports.h"
#include "imuwb/io/calibration_json.h"
#include "imuwb/io/device_alignment.h"
#include "imuwb/io/session_csv.h"
#include "imuwb/io/session_loader.h"
#include "imuwb/io/session_manifest.h"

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
            "\"latency_ms_max\": %.3f, \"longest_silence_s\": %.3f, \"references_not_kept\": "
            "%llu}\n",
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
            s.outage_s, static_cast<unsigned long long>(s.samples_flagged), s.latency_ms_max,
            s.longest_silence_s, static_cast<unsigned long long>(s.references_not_kept));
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
    if (s.references_not_kept > 0)
        std::printf(
            "%llu reference attitudes came without IMU readings and are not kept (a recording "
            "keeps attitudes with its samples): set the unit to send its IMU data with them "
            "(VectorNav $VNYMR or $VNQMR, Xsens acceleration and rate of turn, x-IMU3 inertial "
            "messages)\n",
            static_cast<unsigned long long>(s.references_not_kept));
    if (s.outages > 0)
        std::printf("%llu disconnections, %.2f s in all (gaps in the session's timeline)\n",
                    static_cast<unsigned long long>(s.outages), s.outage_s);
    // A stream that stopped while the link stayed up (a board that hung) is no disconnection.
    if (s.longest_silence_s > 1.0)
        std::printf(
            "no bytes for %.1f s at the longest (a board that stalled, or a "
            "disconnection)\n",
            s.longest_silence_s);
}

// --protocol, --columns, --mavlink-*, --motioncal-variant, --ximu3-earth as the decoder's options.
protocol::DecoderOptions decoderOptions(const Args& args) {
    protocol::DecoderOptions o;
    o.ascii_columns = args.value("columns", "");
    if (args.value("mavlink-system")) o.mavlink_system = args.integer("mavlink-system", 1, 1, 255);
    o.mavlink_imu = args.value("mavlink-imu", "");
    o.motioncal_variant = args.value("motioncal-variant", "");
    o.mavlink_key = args.value("mavlink-key", "");
    o.ximu3_earth = args.value("ximu3-earth", "");
    return o;
}

std::string outputName(const Args& args) {
    const auto out = args.output();
    if (!out) throw UsageError("missing -o NAME");
    std::string name = *out;
    for (const char* ext : {".csv", ".raw"})
        if (name.size() > 4 && name.compare(name.size() - 4, 4, ext) == 0)
            name.resize(name.size() - 4);
    return name;
}

}  // namespace

namespace {

// One device of a recording: from --port [NAME=]PATH (and --reference NAME), or a devices file.
struct DeviceSpec {
    std::string name, port, protocol;
    std::string reference_of;  // empty: a board
    std::optional<long> baud;
};

// --devices FILE: {"devices": [{"name": N, "port": P, "protocol": "auto", "baud": 921600,
// "reference_of": BOARD}, ...]}; every field but name and port optional.
std::vector<DeviceSpec> devicesFile(const std::string& path) {
    nlohmann::json j;
    try {
        j = nlohmann::json::parse(io::readWholeFile(path));
    } catch (const nlohmann::json::parse_error& e) {
        throw UsageError("--devices " + path + ": not JSON: " + e.what());
    }
    if (!j.is_object() || !j.contains("devices") || !j["devices"].is_array() ||
        j["devices"].empty())
        throw UsageError("--devices " + path + ": needs \"devices\": a list of at least one");
    std::vector<DeviceSpec> out;
    for (std::size_t i = 0; i < j["devices"].size(); ++i) {
        const auto& d = j["devices"][i];
        const std::string where = "--devices " + path + ": devices[" + std::to_string(i) + "]";
        auto str = [&](const char* key, bool required) -> std::string {
            if (!d.is_object() || !d.contains(key)) {
                if (required) throw UsageError(where + ": missing \"" + key + "\"");
                return {};
            }
            if (!d[key].is_string()) throw UsageError(where + "." + key + ": must be a string");
            return d[key].get<std::string>();
        };
        DeviceSpec spec{str("name", true), str("port", true), str("protocol", false),
                        str("reference_of", false), std::nullopt};
        if (d.contains("baud")) {
            if (!d["baud"].is_number_integer() || d["baud"].get<long>() < device::kMinBaud_bps ||
                d["baud"].get<long>() > device::kMaxBaud_bps)
                throw UsageError(where + ".baud: must be an integer in " +
                                 std::to_string(device::kMinBaud_bps) + ".." +
                                 std::to_string(device::kMaxBaud_bps));
            spec.baud = d["baud"].get<long>();
        }
        out.push_back(spec);
    }
    return out;
}

std::vector<DeviceSpec> deviceSpecs(const Args& args) {
    std::vector<DeviceSpec> specs;
    if (const auto file = args.value("devices")) {
        if (!args.values("port").empty()) throw UsageError("give --port or --devices, not both");
        specs = devicesFile(*file);
    } else {
        int unnamed = 0;
        for (const std::string& p : args.values("port")) {
            const std::size_t eq = p.find('=');
            const bool named = eq != std::string::npos && p.rfind('/', eq) == std::string::npos;
            DeviceSpec spec;
            spec.name = named ? p.substr(0, eq)
                              : (++unnamed == 1 ? "board" : "device" + std::to_string(unnamed));
            spec.port = named ? p.substr(eq + 1) : p;
            specs.push_back(spec);
        }
        if (specs.empty()) throw UsageError("missing --port PATH (or --devices FILE)");
        if (const auto ref = args.value("reference")) {
            auto it = std::find_if(specs.begin(), specs.end(),
                                   [&](const DeviceSpec& d) { return d.name == *ref; });
            if (it == specs.end() || it == specs.begin())
                throw UsageError("--reference " + *ref +
                                 ": must name one of the --port NAME=PATH devices after the "
                                 "first (the first is the board)");
            it->reference_of = specs.front().name;
        }
    }
    for (DeviceSpec& d : specs) {
        if (const auto why = io::deviceNameError(d.name)) throw UsageError("device: " + *why);
        if (d.protocol.empty()) d.protocol = args.value("protocol", "auto");
        if (d.port.empty()) throw UsageError("device " + d.name + ": no port");
    }
    for (std::size_t i = 0; i < specs.size(); ++i)
        for (std::size_t k = 0; k < i; ++k) {
            if (specs[i].name == specs[k].name)
                throw UsageError("device name '" + specs[i].name + "' given twice");
            if (specs[i].port == specs[k].port)
                throw UsageError("port " + specs[i].port + " given twice");
        }
    for (const DeviceSpec& d : specs)
        if (!d.reference_of.empty()) {
            const auto it = std::find_if(specs.begin(), specs.end(), [&](const DeviceSpec& b) {
                return b.name == d.reference_of && b.reference_of.empty();
            });
            if (it == specs.end())
                throw UsageError("device " + d.name + ": reference_of '" + d.reference_of +
                                 "' is not a board of this recording");
        }
    if (std::all_of(specs.begin(), specs.end(),
                    [](const DeviceSpec& d) { return !d.reference_of.empty(); }))
        throw UsageError("every device is a reference: one must be the board");
    return specs;
}

device::SerialSettings serialSettings(const Args& args, const DeviceSpec& d) {
    device::SerialSettings settings;
    settings.port = QString::fromStdString(d.port);
    settings.baud = static_cast<qint32>(
        d.baud ? *d.baud
               : args.integer("baud", 921600, device::kMinBaud_bps, device::kMaxBaud_bps));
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
    return settings;
}

// The link's statistics, but the samples the CSV holds when a write stopped the recording (the
// decoder took a read more than went down).
device::LinkStatistics recordedStatistics(const DeviceRecording& r) {
    device::LinkStatistics stats = r.statistics();
    if (!r.recorder().failure().empty()) stats.samples = r.recorder().samples();
    return stats;
}

// Why a device's recording is no recording (never connected, nothing decoded), or nothing.
std::optional<std::string> failure(const DeviceRecording& r) {
    if (const std::string& write = r.recorder().failure(); !write.empty())
        return r.label() + ": the recording stopped: " + write +
               (r.recorder().samples() == 0
                    ? ""
                    : "; the " + std::to_string(r.recorder().samples()) +
                          " samples written before it are kept, both files ending at a whole "
                          "line");
    const device::LinkStatistics stats = r.statistics();
    if (!r.everConnected()) {
        const std::string reason = r.lastReason();
        return "never connected to " + r.label() + (reason.empty() ? "" : ": " + reason);
    }
    if (stats.samples == 0) {
        // What the decoder saw says why (e.g. every frame refused for its signature).
        const std::string seen = stats.source.empty() ? "" : "; " + stats.source;
        return r.label() + ": no sample decoded from " + std::to_string(stats.bytes) + " bytes (" +
               (stats.protocol.empty() ? "no known protocol detected"
                                       : "protocol " + stats.protocol) +
               seen + ")";
    }
    return std::nullopt;
}

// Runs the event loop until --seconds, SIGINT or SIGTERM.
void runFor(QCoreApplication& app, double seconds) {
    QTimer poll;
    QObject::connect(&poll, &QTimer::timeout, &app, [&] {
        if (g_interrupted) app.quit();
    });
    poll.start(50);
    if (seconds > 0.0)
        QTimer::singleShot(static_cast<int>(seconds * 1000.0), &app, &QCoreApplication::quit);
    std::signal(SIGINT, onInterrupt);
    std::signal(SIGTERM, onInterrupt);
    app.exec();
}

// After a multi-device recording: each reference aligned with its board (device_alignment.h),
// the heading against the board's robust filter.
io::StoredAlignment alignRecorded(const std::string& folder, const io::SessionDevice& board,
                                  const io::SessionDevice& reference) {
    const Session b = io::loadSession((std::filesystem::path(folder) / board.csv()).string());
    const Session r = io::loadSession((std::filesystem::path(folder) / reference.csv()).string());
    const auto filter = makeFilter("robust");
    io::StoredAlignment a = io::alignDevices(b, r, runFilter(*filter, b.samples), "robust filter");
    a.board = board.name;
    a.reference = reference.name;
    if (a.refused.empty()) a.device_clock_offset_s = io::deviceClockOffset(a, board, reference);
    return a;
}

void printAlignment(const io::StoredAlignment& a) {
    if (!a.refused.empty()) {
        std::printf("%s against %s: not aligned: %s\n", a.reference.c_str(), a.board.c_str(),
                    a.refused.c_str());
        return;
    }
    const EulerZyx e = eulerFromQuat(a.reference_to_board);
    constexpr double kDeg = 180.0 / 3.14159265358979323846;
    std::printf(
        "%s against %s: clock %+.3f ms (sigma %.3f; between the devices' own clocks %+.3f ms), "
        "drift %+.1f ppm; mounting rpy %.3f, %.3f, %.3f deg (sigma %.3f); heading %.3f deg\n",
        a.reference.c_str(), a.board.c_str(), 1e3 * a.clock_offset_s, 1e3 * a.clock_offset_sigma_s,
        1e3 * a.device_clock_offset_s, 1e6 * a.clock_drift, e.roll_rad * kDeg, e.pitch_rad * kDeg,
        e.yaw_rad * kDeg, a.mounting_sigma_rad.maxCoeff() * kDeg, a.heading_offset_rad * kDeg);
}

// Makes `folder` with the parents it lacks; returns the folders it made, the deepest first, for
// a run that keeps nothing to take away again (a folder that was there is the user's).
std::vector<std::filesystem::path> makeFolders(const std::filesystem::path& folder) {
    std::vector<std::filesystem::path> made;
    std::error_code ec;
    for (std::filesystem::path p = std::filesystem::absolute(folder, ec).lexically_normal();
         !p.empty() && p != p.parent_path() && !std::filesystem::exists(p, ec); p = p.parent_path())
        made.push_back(p);
    std::filesystem::create_directories(folder, ec);
    if (ec)
        throw std::runtime_error(folder.string() + ": cannot create the folder: " + ec.message());
    return made;
}

// Several devices into one multi-device session folder (session_manifest.h).
int recordDevices(const Args& args, const std::vector<DeviceSpec>& specs, const std::string& folder,
                  double seconds) {
    std::error_code ec;
    if (std::filesystem::exists(std::filesystem::path(folder) / io::kManifestFileName, ec))
        throw std::runtime_error(folder +
                                 ": already holds a session (manifest.json); give "
                                 "another -o");
    const std::vector<std::filesystem::path> made_folders = makeFolders(folder);
    int argc = 1;
    char arg0[] = "imu-workbench-cli";
    char* qargv[] = {arg0, nullptr};
    QCoreApplication app(argc, qargv);
    io::SessionManifest manifest;
    manifest.recorded_utc = io::utcNowIso8601();
    for (const DeviceSpec& d : specs)
        manifest.devices.push_back({d.name, d.port, d.protocol,
                                    d.reference_of.empty() ? "board" : "reference", d.reference_of,
                                    std::nullopt, std::nullopt, ""});
    const std::string manifest_path =
        (std::filesystem::path(folder) / io::kManifestFileName).string();
    const std::int64_t origin_ns = device::LinkPipeline::nowNs();
    std::vector<std::unique_ptr<DeviceRecording>> recordings;
    // A recording that recorded nothing keeps nothing: its files, the manifest, and the folders
    // this run made (a retry with the same -o must not find "a session" there).
    const auto discard_all = [&] {
        for (auto& r : recordings) r->discardIfEmpty();
        std::error_code ignored;
        std::filesystem::remove(manifest_path, ignored);
        for (const auto& made : made_folders)
            if (!std::filesystem::remove(made, ignored)) break;  // only an empty one
    };
    try {
        // Every device's files first (each refuses one that is there, recorder.h), then the
        // manifest, so that a refusal leaves nothing behind and a crashed session still names
        // its files.
        for (const DeviceSpec& d : specs) {
            const SessionMetadata metadata = {
                {"board", d.name + " (serial " + d.port + ")"},
                {"source",
                 "record port=" + d.port + " protocol=" + d.protocol + " session=" + folder},
                {"recorded_utc", manifest.recorded_utc},
                {"frame", "board axes as the body (FRD if the board's are)"},
                {"role", d.reference_of.empty() ? "board" : "reference of " + d.reference_of}};
            recordings.push_back(std::make_unique<DeviceRecording>(
                d.name + " (" + d.port + ")", (std::filesystem::path(folder) / d.name).string(),
                metadata, serialSettings(args, d), d.protocol, decoderOptions(args), origin_ns));
        }
        io::writeManifest(manifest, manifest_path);
    } catch (...) {
        discard_all();
        throw;
    }
    const auto started = std::chrono::steady_clock::now();
    for (auto& r : recordings) r->start();
    runFor(app, seconds);
    for (auto& r : recordings) r->finish();
    const double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    std::vector<std::string> failures;
    nlohmann::json json_devices = nlohmann::json::array();
    for (std::size_t i = 0; i < recordings.size(); ++i) {
        const DeviceRecording& r = *recordings[i];
        manifest.devices[i].first_sample_host_s = r.firstSampleHostS();
        manifest.devices[i].device_clock_at_first_sample_s = r.deviceClockAtFirstSample();
        const device::LinkStatistics stats = recordedStatistics(r);
        manifest.devices[i].identity = stats.device_identity;
        if (!manifest.devices[i].protocol.empty() && manifest.devices[i].protocol == "auto")
            manifest.devices[i].protocol = stats.protocol.empty() ? "auto" : stats.protocol;
        if (const auto why = failure(r)) failures.push_back(*why);
        if (args.flag("json")) {
            json_devices.push_back({{"name", specs[i].name},
                                    {"samples", stats.samples},
                                    {"lost", stats.samples_lost},
                                    {"rejected_frames", stats.rejected_frames},
                                    {"protocol", stats.protocol},
                                    {"bytes", stats.bytes}});
        } else {
            std::printf("%s: ", specs[i].name.c_str());
            printStatistics(stats, elapsed, false);
        }
    }
    if (std::all_of(recordings.begin(), recordings.end(),
                    [](const auto& r) { return r->recorder().recordedNothing(); })) {
        discard_all();
        if (args.flag("json"))
            std::printf("%s\n",
                        nlohmann::ordered_json{
                            {"recorded", json_devices}, {"seconds", elapsed}, {"kept", false}}
                            .dump(2)
                            .c_str());
        for (const std::string& f : failures) std::fprintf(stderr, "record: %s\n", f.c_str());
        std::fprintf(stderr, "record: nothing was recorded: no file kept in %s\n", folder.c_str());
        return 1;
    }
    if (failures.empty())
        for (const io::SessionDevice& d : manifest.devices)
            if (d.role == "reference")
                manifest.alignments.push_back(
                    alignRecorded(folder, *manifest.device(d.reference_of), d));
    io::writeManifest(manifest, manifest_path);
    for (const io::StoredAlignment& a : manifest.alignments)
        if (!args.flag("json")) printAlignment(a);
    if (args.flag("json")) {
        nlohmann::json out = nlohmann::json::parse(io::manifestJson(manifest));
        out["recorded"] = json_devices;
        out["seconds"] = elapsed;
        std::printf("%s\n", out.dump(2).c_str());
    }
    for (const std::string& f : failures) std::fprintf(stderr, "record: %s\n", f.c_str());
    if (!failures.empty()) return 1;
    if (!args.flag("json")) std::printf("wrote %s\n", manifest_path.c_str());
    return 0;
}

}  // namespace

int runRecord(const ArgList& argv) {
    const Args args(argv,
                    {"port", "devices", "reference", "protocol", "columns", "mavlink-system",
                     "mavlink-imu", "mavlink-key", "motioncal-variant", "ximu3-earth", "baud",
                     "data-bits", "parity", "seconds", "o", "output"},
                    {"json", "no-dtr"});
    const std::vector<DeviceSpec> specs = deviceSpecs(args);
    const std::string name = outputName(args);
    // 0 = until interrupted; at most a week (a QTimer's milliseconds fit an int up to 24 days).
    const double seconds = args.number("seconds", 0.0, 0.0, 7.0 * 86400.0);
    const bool one_device = specs.size() == 1 && !args.value("devices") &&
                            args.values("port").front().find('=') == std::string::npos;
    if (!one_device) return recordDevices(args, specs, name, seconds);

    const DeviceSpec& d = specs.front();
    int argc = 1;
    char arg0[] = "imu-workbench-cli";
    char* qargv[] = {arg0, nullptr};
    QCoreApplication app(argc, qargv);
    const SessionMetadata metadata = {
        {"board", "serial " + d.port},
        {"source", "record port=" + d.port + " protocol=" + d.protocol},
        {"recorded_utc", io::utcNowIso8601()},
        {"frame", "board axes as the body (FRD if the board's are)"}};
    DeviceRecording recording(d.port, name, metadata, serialSettings(args, d), d.protocol,
                              decoderOptions(args), std::nullopt);
    const auto started = std::chrono::steady_clock::now();
    recording.start();
    runFor(app, seconds);
    recording.finish();
    const double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    printStatistics(recordedStatistics(recording), elapsed, args.flag("json"));
    if (const auto why = failure(recording)) {
        const bool removed = recording.discardIfEmpty();
        std::fprintf(stderr, "record: %s%s\n", why->c_str(),
                     removed ? " (nothing was recorded: no file kept)" : "");
        return 1;
    }
    if (!args.flag("json"))
        std::printf("wrote %s and %s\n", recording.recorder().rawPath().c_str(),
                    recording.recorder().csvPath().c_str());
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

namespace {

// A multi-device session folder: each device's raw bytes through its decoder again; with -o, a
// new session folder with the CSVs and the manifest (its alignments kept: the same decoders give
// the same session times).
int replayDevices(const Args& args, const std::string& input) {
    if (args.value("speed") && args.value("speed", "max") != "max")
        throw UsageError("--speed: a multi-device session is replayed at max speed only");
    const std::string manifest_path = io::manifestPath(input);
    const io::SessionManifest m = io::readManifest(manifest_path);
    const std::filesystem::path folder = std::filesystem::path(manifest_path).parent_path();
    const auto out = args.output();
    std::error_code same_ec;
    if (out && std::filesystem::equivalent(*out, folder, same_ec))
        throw UsageError("-o " + *out + " is the session being replayed");
    std::vector<Session> sessions;
    for (const io::SessionDevice& d : m.devices) {
        const std::string raw_path = (folder / d.raw()).string();
        const device::RawRecording raw = device::readRawRecording(raw_path);
        device::LinkPipeline pipeline(d.protocol.empty() ? "auto" : d.protocol,
                                      decoderOptions(args), false);
        pipeline.setHostOrigin(0);  // the raw's times count from the session's start
        Session s = device::decodeRawRecording(raw, pipeline);
        if (s.samples.empty()) throw std::runtime_error(raw_path + ": no samples decoded");
        s.setMetadata("source", "replay of " + raw_path);
        if (!args.flag("json")) std::printf("%s: ", d.name.c_str());
        printStatistics(pipeline.statistics(),
                        raw.records.empty() ? 0.0 : raw.records.back().host_ns * 1e-9,
                        args.flag("json"));
        sessions.push_back(std::move(s));
    }
    if (!out) return 0;
    // Everything is decoded before anything is written; each file atomically, the manifest last.
    std::error_code ec;
    if (std::filesystem::exists(std::filesystem::path(*out) / io::kManifestFileName, ec))
        throw std::runtime_error(*out + ": already holds a session (manifest.json)");
    std::filesystem::create_directories(*out, ec);
    if (ec) throw std::runtime_error(*out + ": cannot create the folder: " + ec.message());
    for (std::size_t i = 0; i < m.devices.size(); ++i)
        io::writeSessionCsv(sessions[i],
                            (std::filesystem::path(*out) / m.devices[i].csv()).string());
    io::writeManifest(m, (std::filesystem::path(*out) / io::kManifestFileName).string());
    if (!args.flag("json")) std::printf("wrote %s\n", out->c_str());
    return 0;
}

}  // namespace

int runReplay(const ArgList& argv) {
    const Args args(argv,
                    {"protocol", "columns", "mavlink-system", "mavlink-imu", "mavlink-key",
                     "motioncal-variant", "ximu3-earth", "speed", "o", "output"},
                    {"json"});
    std::string input = args.onePositional("NAME");
    if (io::isMultiDeviceSession(input)) return replayDevices(args, input);
    if (!std::filesystem::exists(input) && std::filesystem::exists(input + ".raw")) input += ".raw";
    const std::string speed = args.value("speed", "max");
    double factor = 0.0;  // 0: as fast as possible
    if (speed != "max") {
        factor = args.number("speed", 1.0, 1e-3, 1e6);
    }
    const auto out = args.output({input});
    // NAME.csv beside NAME.raw is the recording's too (its metadata, its temperature column),
    // though the replay does not read it.
    std::error_code same_ec;
    const std::filesystem::path own_csv = std::filesystem::path(input).replace_extension(".csv");
    if (out && std::filesystem::equivalent(*out, own_csv, same_ec))
        throw UsageError("-o " + *out + " is the recording's own decoded session (" +
                         own_csv.string() + ", written while it recorded): give another -o");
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
    const Args args(argv, {"port", "baud", "timeout"}, {"accept-failed", "no-dtr"});
    const auto port = args.value("port");
    if (!port) throw UsageError("missing --port PATH");
    const std::string& profile_path = args.onePositional("PROFILE.json");
    const calib::CalibrationProfile profile = io::readCalibrationProfile(profile_path);
    refuseLogResidual(profile_path, profile, true);
    refuseFailedProfile(args, profile_path, {"magnetometer"});  // what the packet carries
    int argc = 1;
    char arg0[] = "imu-workbench-cli";
    char* qargv[] = {arg0, nullptr};
    QCoreApplication app(argc, qargv);
    device::SerialSettings settings;
    settings.port = QString::fromStdString(*port);
    settings.baud = static_cast<qint32>(
        args.integer("baud", 115200, device::kMinBaud_bps, device::kMaxBaud_bps));
    settings.dtr = !args.flag("no-dtr");
    const int timeout_ms = static_cast<int>(args.number("timeout", 5.0, 0.1, 600.0) * 1000.0);
    // A path that is not there is no board that fails to echo (it waited the whole timeout and
    // said "no echo from the board").
    if (!QFileInfo::exists(settings.port))
        throw std::runtime_error(*port + ": no such port; nothing was sent");
    // The GUI's Send (live_session.h): the packet again every second until the echo matches.
    device::LiveSession session;
    QObject::connect(&session, &device::LiveSession::connectionChanged, &app,
                     [](bool up, const QString& reason) {
                         if (!up) std::fprintf(stderr, "%s\n", reason.toStdString().c_str());
                     });
    bool verified = false;
    std::string said;
    QObject::connect(&session, &device::LiveSession::calibrationEcho, &app,
                     [&](bool matched, const QString& message) {
                         verified = matched;
                         said = message.toStdString();
                         app.quit();
                     });
    session.open(settings, "motioncal");
    session.sendCalibration(profile, timeout_ms);
    app.exec();
    QObject::disconnect(&session, nullptr, nullptr, nullptr);  // its close is no news
    std::printf("%s\n", said.c_str());
    return verified ? 0 : 1;
}

}  // namespace imuwb::cli
