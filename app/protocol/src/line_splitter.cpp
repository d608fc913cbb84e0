// SPDX-License-Identifier: GPL-3.0-or-later
#include "line_splitter.h"

#include <charconv>
#include <cmath>

namespace imuwb::protocol {

bool parseNumberFields(std::string_view text, std::vector<double>& out) {
    out.clear();
    std::size_t i = 0;
    while (i < text.size()) {
        while (i < text.size() && (text[i] == ',' || text[i] == '\t' || text[i] == ' ')) ++i;
        if (i >= text.size()) break;
        std::size_t j = i;
        while (j < text.size() && text[j] != ',' && text[j] != '\t' && text[j] != ' ') ++j;
        double v = 0.0;
        const char* first = text.data() + i;
        const char* last = text.data() + j;
        if (*first == '+') ++first;
        const auto [ptr, ec] = std::from_chars(first, last, v);
        if (ec != std::errc() || ptr != last || !std::isfinite(v)) return false;
        out.push_back(v);
        i = j;
    }
    return true;
}

}  // namespace imuwb::protocol
