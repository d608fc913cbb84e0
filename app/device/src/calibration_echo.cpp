// SPDX-License-Identifier: GPL-3.0-or-later
#include "imuwb/device/calibration_echo.h"

namespace imuwb::device {

CalibrationEchoCheck::CalibrationEchoCheck(const calib::CalibrationProfile& profile)
    : packet_(io::motionCalPacket(profile)), sent_(*protocol::decodeMotionCalPacket(packet_)) {}

std::optional<std::string> CalibrationEchoCheck::feed(const std::string& message) {
    if (message.rfind("Cal1:", 0) == 0) {
        cal1_ = message;
        return std::nullopt;
    }
    if (cal1_.empty() || message.rfind("Cal2:", 0) != 0) return std::nullopt;
    const auto echo = protocol::parseMotionCalEcho(cal1_, message);
    cal1_.clear();
    if (!echo) return std::string("malformed echo");
    return protocol::motionCalEchoMismatch(sent_, *echo);
}

}  // namespace imuwb::device
