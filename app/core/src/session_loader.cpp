// SPDX-License-Identifier: GPL-3.0-or-later
#include "imuwb/io/session_loader.h"

#include <algorithm>
#include <filesystem>
#include <stdexcept>

#include "imuwb/flightlog/flight_log_session.h"
#include "imuwb/io/atomic_file.h"
#include "imuwb/io/broad_dataset.h"
#include "imuwb/io/session_csv.h"

namespace imuwb::io {

std::string supportedInputs() {
    return ".csv (session), .mat (BROAD trial), .ulg (PX4 ULog), .tlog (MAVLink telemetry log)";
}

Session loadSession(const std::string& path) {
    std::string ext = std::filesystem::path(path).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char c) { return std::tolower(c); });
    if (ext == ".csv") return readSessionCsv(path);
    if (ext == ".mat") return readBroadTrial(path);
    if (ext == ".ulg" || ext == ".tlog") {
        try {
            if (ext == ".ulg") return flightlog::ulogSession(flightlog::readUlog(path));
            const std::string text = readWholeFile(path);
            return flightlog::tlogSession(std::vector<std::uint8_t>(text.begin(), text.end()),
                                          path);
        } catch (const flightlog::UlogError& e) {
            const std::string what = e.what();
            throw std::runtime_error(what.rfind(path, 0) == 0 ? what : path + ": " + what);
        }
    }
    throw std::runtime_error(path + ": unsupported input '" + ext +
                             "' (supported: " + supportedInputs() + ")");
}

}  // namespace imuwb::io
