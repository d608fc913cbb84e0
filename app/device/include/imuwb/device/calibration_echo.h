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
    // Feeds one message from the board (LinkPipeline::takeMessages). Once a Cal2: line follows
    // a Cal1: line, the verdict: "" when the echo matches what was sent, else what differs.
    std::optional<std::string> feed(const std::string& message);

  private:
    std::array<std::uint8_t, protocol::kMotionCalPacketBytes> packet_;
    protocol::MotionCalValues sent_;
    std::string cal1_;
};

}  // namespace imuwb::device
