// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Opens any supported session input by its file name: .csv (session_csv.h), .mat (BROAD,
// broad_dataset.h), .ulg, .bin and .tlog (flight logs), a multi-device session's folder (its
// manifest.json, session_manifest.h). A multi-device session opens as its board's, with the
// reference device's attitude aligned to it as the reference; when that alignment was refused
// it has no reference (not the board's own in-stream attitude), and the metadata
// `reference_alignment` ("refused: WHY") and `reference_device` say so.

#include <string>

#include "imuwb/imu_sample.h"

namespace imuwb::io {

Session loadSession(const std::string& path);
// For a multi-device session whose reference device could not be aligned, that device and why
// ("ref (xsens on /dev/pts/1) was not aligned with the board: clock: ..."); else nullptr.
const std::string* unalignedReferenceDevice(const Session& session);
// Whether loadSession() reads `path` as a flight log (.ulg, .bin, .tlog, in any case).
bool isFlightLog(const std::string& path);
// The extensions loadSession() accepts, for messages and file dialogs.
std::string supportedInputs();
// The file name's extension in lower case (".bin" for ArduPilot's "00000042.BIN").
std::string lowerExtension(const std::string& path);

}  // namespace imuwb::io
