// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Whole-file reads and atomic writes (a temporary file beside the target, then rename), so a
// crash or a full disk never leaves a half-written file under the target's name.

#include <string>
#include <string_view>

namespace imuwb::io {

// Throws std::runtime_error naming the path and the reason.
std::string readWholeFile(const std::string& path);
void writeFileAtomically(const std::string& path, std::string_view contents);

}  // namespace imuwb::io
