// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// A board's id in the registry, a profile and a multi-device session: a serial number, a MAC, a
// stream's identity (Decoder::deviceIdentity) or a name a user gives.

#include <optional>
#include <string>

namespace imuwb::io {

// 1 to 64 characters of A-Z a-z 0-9 . _ - :; otherwise why not, naming the id.
std::optional<std::string> boardIdError(const std::string& id);

}  // namespace imuwb::io
