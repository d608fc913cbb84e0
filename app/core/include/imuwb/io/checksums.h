// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// The CRCs the wire formats use (parameters as in the CRC RevEng catalogue).

#include <cstdint>
#include <span>

namespace imuwb::io {

// CRC-16/MODBUS: poly 0x8005 reflected (0xA001), init 0xFFFF, no final xor; check("123456789")
// = 0x4B37. MotionCal's calibration packet.
std::uint16_t crc16Modbus(std::span<const std::uint8_t> bytes);

}  // namespace imuwb::io
