// SPDX-License-Identifier: GPL-3.0-or-later
#include "imuwb/device/calibration_echo.h"

namespace imuwb::device {

CalibrationEchoCheck::CalibrationEchoCheck(const calib::CalibrationProfile& profile)
    : packet_(io::motionCalPacket(profile)), sent_(*protocol::decodeMotionCalPacket(packet_)) {}

bool CalibrationEchoCheck::feed(const std::string& message) {
    if (message.rfind("Cal1:", 0) == 0) {
        cal1_ = message;
        return false;
    }
    if (cal1_.empty() || message.rfind("Cal2:", 0) != 0) return false;
    const auto echo = protocol::parseMotionCalEcho(cal1_, message);
    cal1_.clear();
    const std::string mismatch =
        echo ? protocol::motionCalEchoMismatch(sent_, *echo) : std::string("malformed echo");
    if (mismatch.empty()) return true;
    last_mismatch_ = mismatch;
    return false;
}

std::string CalibrationEchoCheck::verdictWithoutMatch() const {
    return last_mismatch_ ? "the echo does not match: " + *last_mismatch_
                          : std::string("no Cal1:/Cal2: echo from the board");
}

}  // namespace imuwb::device
