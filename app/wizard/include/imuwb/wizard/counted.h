// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// A count with its noun in the right number ("1 pose", "6 poses"): the wizard's lines read as
// sentences, never "1 poses".

#include <cstddef>
#include <string>
#include <string_view>

namespace imuwb::wizard {

inline std::string counted(std::size_t n, std::string_view singular) {
    std::string out = std::to_string(n) + " " + std::string(singular);
    if (n != 1) out += "s";
    return out;
}

}  // namespace imuwb::wizard
