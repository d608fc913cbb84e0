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

}  // namespace

Session loadSession(const std::string& path) {
    std::error_code ec;
    if (!std::filesystem::exists(path, ec)) throw std::runtime_error(path + ": no such file");
    std::string ext = std::filesystem::path(path).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char c) { return std::tolower(c); });
    if (ext == ".csv") {
        const std::string text = readWholeFile(path);
        refuseBinary(path, text);
        return parseSessionCsv(text, path);
    }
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
