// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Opens any supported session input by its file name: .csv (session_csv.h), .mat (BROAD,
// broad_dataset.h).

#include <string>

#include "imuwb/imu_sample.h"

namespace imuwb::io {

Session loadSession(const std::string& path);
// Whether loadSession() reads `path` as a flight log (.ulg, .tlog, in any case).
bool isFlightLog(const std::string& path);
// The extensions loadSession() accepts, for messages and file dialogs.
std::string supportedInputs();

}  // namespace imuwb::io
