// SPDX-License-Identifier: GPL-3.0-or-later
#include "imuwb/io/board_id.h"

#include <cctype>

namespace imuwb::io {

std::optional<std::string> boardIdError(const std::string& id) {
    if (id.empty() || id.size() > 64)
        return "a board id must be 1 to 64 characters, not " + std::to_string(id.size());
    for (const char c : id)
        if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '_' || c == '-' ||
              c == ':'))
            return "a board id may hold only A-Z a-z 0-9 . _ - :, not '" + std::string(1, c) +
                   "' (in '" + id + "')";
    return std::nullopt;
}

}  // namespace imuwb::io
