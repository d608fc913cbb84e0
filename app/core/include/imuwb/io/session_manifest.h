// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// A multi-device session (issue 16, point 1): a folder holding one recording per device
// (recorder.h: NAME.raw + NAME.csv) and manifest.json, which says what each file is:
//
//   {"format": "imu-workbench multi-device session", "version": 1,
//    "recorded_utc": "...", "host_clock": "steady clock, s since the session started",
//    "devices": [{"name": "board", "port": "/dev/ttyUSB0", "protocol": "native",
//                 "role": "board", "csv": "board.csv", "raw": "board.raw",
//                 "first_sample_host_s": 0.012, "device_clock_at_first_sample_s": 812.4},
//                {"name": "vn100", ..., "role": "reference", "reference_of": "board"}],
//    "alignments": [{"reference": "vn100", "board": "board", "clock_offset_s": ..., ...}]}
//
// Every device's host_time_s column counts from the same instant (the session's start), so two
// devices' host times compare directly. t_s is each device's own clock since its first sample;
// device_clock_at_first_sample_s (absent for a format without a clock) gives it back.
// The manifest is written atomically when the session starts and again when it ends, so a
// crashed recording still has one that names its files.

#include <optional>
#include <string>
#include <vector>

#include "imuwb/frames.h"

namespace imuwb::io {

// 1 to 40 characters of A-Z a-z 0-9 _ -: it names the device's files inside the folder.
std::optional<std::string> deviceNameError(const std::string& name);

struct SessionDevice {
    std::string name, port, protocol;
    std::string role = "board";  // "board" or "reference"
    std::string reference_of;    // for a reference: the device it is the reference of
    std::optional<double> first_sample_host_s, device_clock_at_first_sample_s;
    // Who the device is, as its stream said (Decoder::deviceIdentity; a registry id, board_id.h);
    // empty when it said nothing.
    std::string identity;
    std::string csv() const { return name + ".csv"; }
    std::string raw() const { return name + ".raw"; }
};

// The alignment of a reference with its board (calib/clock_alignment.h,
// calib/mounting_alignment.h), in the session times of the two CSVs (t_s), or why there is none.
struct StoredAlignment {
    std::string reference, board;
    std::string refused;  // non-empty: the reason there is no alignment; the rest is unset
    double clock_t0_s = 0.0, clock_offset_s = 0.0, clock_offset_sigma_s = 0.0;
    double clock_drift = 0.0, clock_drift_sigma = 0.0;  // s per s
    // The reference's session time at the board's (calib::ClockAlignment::referenceTime).
    double referenceTime(double board_t_s) const {
        return board_t_s + clock_offset_s + clock_drift * (board_t_s - clock_t0_s);
    }
    // The same offset between the devices' own clocks (reference clock = board clock + this at
    // board clock clock_t0_s + the board's clock at its first sample); NaN without clocks.
    double device_clock_offset_s = 0.0;
    Quat reference_to_board = Quat::Identity();  // v_board = R v_reference
    Vec3 mounting_sigma_rad = Vec3::Zero();
    double heading_offset_rad = 0.0, heading_offset_sigma_rad = 0.0;
    std::string heading_from;  // the board attitude the heading offset was taken against
};

struct SessionManifest {
    std::string recorded_utc;
    std::vector<SessionDevice> devices;
    std::vector<StoredAlignment> alignments;

    const SessionDevice* device(const std::string& name) const;
    // The board the session is about: the first device whose role is "board".
    const SessionDevice& board() const;
    // The reference marked for `board`, if any.
    const SessionDevice* referenceOf(const std::string& board) const;
    const StoredAlignment* alignment(const std::string& reference) const;
};

inline constexpr const char* kManifestFileName = "manifest.json";

// A folder with manifest.json, or the manifest itself.
bool isMultiDeviceSession(const std::string& path);
// The manifest's path for `path` (a folder or the manifest).
std::string manifestPath(const std::string& path);

// Throws std::runtime_error naming the file and the field: not JSON, another format, a version
// other than 1, no device, a name out of range or repeated, a role other than board/reference,
// a reference_of that names no board, or a non-finite number.
SessionManifest readManifest(const std::string& path);
std::string manifestJson(const SessionManifest& manifest);
void writeManifest(const SessionManifest& manifest, const std::string& path);  // atomically

}  // namespace imuwb::io
