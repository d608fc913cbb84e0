// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Sending a profile to a board as MotionCal's calibration packet (calibration_exports.h) and
// checking the board's Cal1:/Cal2: echo of it, for the CLI's send-calibration and the GUI.

#include <optional>
#include <string>

#include "imuwb/io/calibration_exports.h"

namespace imuwb::device {

class CalibrationEchoCheck {
  public:
    // Throws io::ExportError for a profile without a magnetometer calibration.
    explicit CalibrationEchoCheck(const calib::CalibrationProfile& profile);
    const std::array<std::uint8_t, protocol::kMotionCalPacketBytes>& packet() const {
        return packet_;
    }
    // The packet is sent again this often until the echo matches: a board that a DTR reset sent
    // to its bootloader loses what arrives in its first second or two.
    static constexpr int kResendInterval_ms = 1000;
    // Feeds one message from the board (LinkPipeline::takeMessages); true once a Cal2: line
    // after a Cal1: line matches what was sent. An echo that does not match is kept
    // (verdictWithoutMatch) and waited past: boards print their stored calibration every so
    // often (PJRC's sketch), and the one printed before the packet was taken is the old one.
    bool feed(const std::string& message);
    // When no echo matched in the time given: what the last one differed in, or that none came.
    std::string verdictWithoutMatch() const;
    // Whether any Cal1:/Cal2: echo came (one that did not match included).
    bool echoed() const { return last_mismatch_.has_value(); }

  private:
    std::array<std::uint8_t, protocol::kMotionCalPacketBytes> packet_;
    protocol::MotionCalValues sent_;
    std::string cal1_;
    std::optional<std::string> last_mismatch_;
};

}  // namespace imuwb::device
