// SPDX-License-Identifier: GPL-3.0-or-later
#include "imuwb/io/session_loader.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <stdexcept>

#include "imuwb/evaluation.h"
#include "imuwb/filter_factory.h"
#include "imuwb/flightlog/flight_log_session.h"
#include "imuwb/io/atomic_file.h"
#include "imuwb/io/broad_dataset.h"
#include "imuwb/io/device_alignment.h"
#include "imuwb/io/session_csv.h"
#include "imuwb/io/session_manifest.h"

namespace imuwb::io {

std::string supportedInputs() {
    return ".csv (session), a multi-device session (a folder with manifest.json), .mat (BROAD "
           "trial), .ulg (PX4 ULog), .bin (ArduPilot DataFlash log), .tlog (MAVLink telemetry log)";
}

namespace {

// A session CSV is text: a NUL byte or invalid UTF-8 in its first 4 KiB means another kind of
// file was given (a binary renamed .csv), which the column parser would report as an unknown
// column full of mojibake.
void refuseBinary(const std::string& path, std::string_view head) {
    head = head.substr(0, 4096);
    std::size_t i = 0;
    while (i < head.size()) {
        const auto c = static_cast<unsigned char>(head[i]);
        std::size_t extra = c < 0x80           ? 0
                            : (c >> 5) == 0x6  ? 1
                            : (c >> 4) == 0xE  ? 2
                            : (c >> 3) == 0x1E ? 3
                                               : 99;
        bool bad = c == 0 || extra == 99;
        for (std::size_t k = 1; !bad && k <= extra && i + k < head.size(); ++k)
            bad = (static_cast<unsigned char>(head[i + k]) & 0xC0) != 0x80;
        if (bad)
            throw std::runtime_error(
                path + ": not a session CSV: byte " + std::to_string(i) +
                " is binary data, not text. The workbench reads " + supportedInputs() +
                ", and raw recordings (.raw, with imu-workbench-cli replay or the GUI's Open)");
        i += extra + 1;
    }
}

Session loadCsv(const std::string& path) {
    const std::string text = readWholeFile(path);
    refuseBinary(path, text);
    return parseSessionCsv(text, path);
}

std::string degrees(double rad, int decimals = 3) {
    char b[32];
    std::snprintf(b, sizeof b, "%.*f", decimals, rad * 180.0 / 3.14159265358979323846);
    return b;
}

// A multi-device session (session_manifest.h) as its board's session, the reference device's
// attitude aligned into the board's frames as its reference: what evaluate, replay and the GUI
// compare with. The manifest's alignment is used when it has one; otherwise it is estimated
// here, the heading against the robust filter.
Session loadMultiDeviceSession(const std::string& path) {
    const std::string manifest_path = manifestPath(path);
    const SessionManifest m = readManifest(manifest_path);
    const std::filesystem::path folder = std::filesystem::path(manifest_path).parent_path();
    const SessionDevice& board_device = m.board();
    Session board = loadCsv((folder / board_device.csv()).string());
    board.setMetadata("devices", std::to_string(m.devices.size()) + " in " + manifest_path);
    const SessionDevice* ref_device = m.referenceOf(board_device.name);
    if (!ref_device) return board;
    const Session reference = loadCsv((folder / ref_device->csv()).string());
    StoredAlignment a;
    if (const StoredAlignment* stored = m.alignment(ref_device->name)) {
        a = *stored;
    } else {
        const auto filter = makeFilter("robust");
        a = alignDevices(board, reference, runFilter(*filter, board.samples), "robust filter");
    }
    const std::string who = ref_device->name + " (" + ref_device->protocol + " on " +
                            (ref_device->port.empty() ? "?" : ref_device->port) + ")";
    if (!a.refused.empty()) {
        // The reference is the reference device's: an attitude in the board's own stream (its
        // firmware's estimate) is not scored in its place.
        board.reference.clear();
        board.setMetadata("reference_alignment", "refused: " + a.refused);
        board.setMetadata("reference_device",
                          who + " was not aligned with the board: " + a.refused);
        return board;
    }
    board.reference = alignedReferenceAtBoard(board, reference, a);
    char clock[160];
    std::snprintf(clock, sizeof clock, "clock %+.3f ms, %+.1f ppm", 1e3 * a.clock_offset_s,
                  1e6 * a.clock_drift);
    const EulerZyx e = eulerFromQuat(a.reference_to_board);
    board.setMetadata("reference", who + ", aligned (" + clock + "; mounting rpy " +
                                       degrees(e.roll_rad, 2) + ", " + degrees(e.pitch_rad, 2) +
                                       ", " + degrees(e.yaw_rad, 2) + " deg; heading " +
                                       degrees(a.heading_offset_rad, 2) + " deg)");
    board.setMetadata("reference_alignment", "ok");
    return board;
}

}  // namespace

std::string lowerExtension(const std::string& path) {
    std::string ext = std::filesystem::path(path).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char c) { return std::tolower(c); });
    return ext;
}

const std::string* unalignedReferenceDevice(const Session& session) {
    const std::string* device = session.findMetadata("reference_device");
    const std::string* alignment = session.findMetadata("reference_alignment");
    return device && alignment && alignment->rfind("refused", 0) == 0 ? device : nullptr;
}

bool isFlightLog(const std::string& path) {
    const std::string ext = lowerExtension(path);
    return ext == ".ulg" || ext == ".bin" || ext == ".tlog";
}

Session loadSession(const std::string& path) {
    std::error_code ec;
    if (!std::filesystem::exists(path, ec)) throw std::runtime_error(path + ": no such file");
    if (isMultiDeviceSession(path)) return loadMultiDeviceSession(path);
    const std::string ext = lowerExtension(path);
    if (ext == ".csv") return loadCsv(path);
    if (ext == ".mat") return readBroadTrial(path);
    if (isFlightLog(path)) {
        try {
            if (ext == ".ulg") return flightlog::ulogSession(flightlog::readUlog(path));
            if (ext == ".bin") return flightlog::dataflashSession(flightlog::readDataflash(path));
            const std::string text = readWholeFile(path);
            return flightlog::tlogSession(std::vector<std::uint8_t>(text.begin(), text.end()),
                                          path);
        } catch (const std::runtime_error& e) {  // UlogError, DataflashError
            const std::string what = e.what();
            throw std::runtime_error(what.rfind(path, 0) == 0 ? what : path + ": " + what);
        }
    }
    if (ext == ".raw")
        throw std::runtime_error(path +
                                 ": a recording of a port's bytes, not a session: its session is "
                                 "the .csv recorded beside it, or decode the bytes again with "
                                 "`imu-workbench-cli replay " +
                                 path + " -o NAME`");
    throw std::runtime_error(path + ": unsupported input '" + ext +
                             "' (supported: " + supportedInputs() + ")");
}

}  // namespace imuwb::io
