// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Lines of a text protocol: CR, LF and CRLF all end a line (MotionCal ends lines with CR only,
// most boards send LF or CRLF). A line longer than the limit is garbage up to the next end.

#include <cstdint>
#include <functional>
#include <span>
#include <string>

#include "imuwb/protocol/decoder.h"

namespace imuwb::protocol {

class LineSplitter {
  public:
    explicit LineSplitter(std::size_t max_line = 512) : max_line_(max_line) {}
    // Calls on_line for each complete, non-empty line (without its end).
    template <class OnLine>
    void feed(std::span<const std::uint8_t> bytes, DecoderStats& stats, OnLine&& on_line) {
        for (const std::uint8_t b : bytes) {
            if (b == '\r' || b == '\n') {
                if (overflowed_) {
                    overflowed_ = false;
                } else if (!line_.empty()) {
                    on_line(line_);
                }
                line_.clear();
                continue;
            }
            if (overflowed_) {
                ++stats.garbage_bytes;
                continue;
            }
            line_.push_back(static_cast<char>(b));
            if (line_.size() > max_line_) {
                stats.garbage_bytes += line_.size();
                line_.clear();
                overflowed_ = true;
            }
        }
    }

  private:
    std::size_t max_line_;
    std::string line_;
    bool overflowed_ = false;
};

// Splits `text` at commas, tabs and spaces (runs count once) and parses every field as a
// number; false when a field is not a finite number.
bool parseNumberFields(std::string_view text, std::vector<double>& out);

}  // namespace imuwb::protocol
