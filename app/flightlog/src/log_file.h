// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// A flight log file's bytes, whole, with the reader's own error type for a file that cannot be
// read.

#include <cerrno>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

namespace imuwb::flightlog {

template <class Error>
std::vector<std::uint8_t> readLogBytes(const std::string& path) {
    std::error_code ec;
    if (std::filesystem::is_directory(path, ec)) throw Error(path + ": is a folder, not a file");
    std::ifstream in(path, std::ios::binary);
    if (!in) throw Error(path + ": cannot be opened: " + std::strerror(errno));
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

}  // namespace imuwb::flightlog
