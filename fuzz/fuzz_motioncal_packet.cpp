// SPDX-License-Identifier: GPL-3.0-or-later
// libFuzzer target for MotionCal's calibration packet and its echo (motioncal_packet.h; issue
// 14, point 9): any bytes must decode to a packet or nothing, a decoded packet must encode back
// to the same bytes, and any text split into two lines must parse to finite values or nothing,
// never a crash or a sanitizer report.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <string>

#include "imuwb/protocol/motioncal_packet.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    using namespace imuwb::protocol;
    const std::span bytes(data, size);
    if (size >= kMotionCalPacketBytes)
        if (const auto v = decodeMotionCalPacket(bytes.first(kMotionCalPacketBytes))) {
            const auto again = encodeMotionCalPacket(*v);
            // NaN payloads do not survive float -> double -> float bit for bit; all else must.
            if (v->hard_iron_uT.allFinite() && std::isfinite(v->field_uT) &&
                v->soft_iron.allFinite() &&
                std::memcmp(again.data() + 26, data + 26, kMotionCalPacketBytes - 26 - 2) != 0)
                std::abort();
        }
    const std::string text(reinterpret_cast<const char*>(data), size);
    const std::size_t newline = text.find('\n');
    const std::string cal1 = text.substr(0, newline);
    const std::string cal2 = newline == std::string::npos ? "" : text.substr(newline + 1);
    if (const auto echo = parseMotionCalEcho(cal1, cal2)) {
        if (!echo->hard_iron_uT.allFinite() || !std::isfinite(echo->field_uT) ||
            !echo->soft_iron.allFinite())
            std::abort();
        (void)motionCalEchoMismatch(*echo, *echo);
    }
    return 0;
}
