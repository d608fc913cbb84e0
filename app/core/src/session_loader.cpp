// SPDX-License-Identifier: GPL-3.0-or-later
#include "imuwb/io/session_loader.h"

#include <algorithm>
#include <filesystem>
#include <stdexcept>

#include "imuwb/io/broad_dataset.h"
#include "imuwb/io/session_csv.h"

namespace imuwb::io {

std::string supportedInputs() { return ".csv (session), .mat (BROAD trial)"; }

Session loadSession(const std::string& path) {
    std::string ext = std::filesystem::path(path).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char c) { return std::tolower(c); });
    if (ext == ".csv") return readSessionCsv(path);
    if (ext == ".mat") return readBroadTrial(path);
    throw std::runtime_error(path + ": unsupported input '" + ext +
                             "' (supported: " + supportedInputs() + ")");
}

}  // namespace imuwb::io
