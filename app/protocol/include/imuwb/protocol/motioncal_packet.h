// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// MotionCal's host-to-board calibration packet and the board's echo of it
// (../shared/notes/serial-formats.md), beside the other wire formats:
//   68 bytes: 117, 84, then 16 little-endian float32 (accelerometer offsets 3 and gyro offsets 3,
//   sent as 0; hard iron 3 [uT]; field strength [uT]; soft-iron diagonal 00 11 22; soft-iron
//   off-diagonal 01 02 12), then CRC-16/MODBUS of the first 66 bytes, low byte first. The board
//   checks that the CRC over all 68 bytes is 0 and echoes `Cal1:` (ten numbers: the six offsets,
//   the hard iron, the field) and `Cal2:` (the nine soft-iron entries, row by row).
// Pure functions over bytes and text: the board link, the simulated board and a fuzzer share them.

#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string>

#include "imuwb/imu_sample.h"

namespace imuwb::protocol {

// CRC-16/MODBUS: poly 0x8005 reflected (0xA001), init 0xFFFF, no final xor; check("123456789")
// = 0x4B37 (the CRC RevEng catalogue).
std::uint16_t crc16Modbus(std::span<const std::uint8_t> bytes);

inline constexpr std::size_t kMotionCalPacketBytes = 68;

// The magnetometer part of a packet or an echo, in the board's own (sensor) axes.
struct MotionCalValues {
    Vec3 hard_iron_uT = Vec3::Zero();
    double field_uT = 0.0;
    Eigen::Matrix3d soft_iron = Eigen::Matrix3d::Identity();  // symmetric
};

std::array<std::uint8_t, kMotionCalPacketBytes> encodeMotionCalPacket(const MotionCalValues& v);
// nullopt unless the bytes are 68, carry the signature and a CRC over all of them of 0.
std::optional<MotionCalValues> decodeMotionCalPacket(std::span<const std::uint8_t> packet);
// From the `Cal1:` (ten numbers) and `Cal2:` (nine) lines; nullopt when either is malformed or
// holds a number that is not finite.
std::optional<MotionCalValues> parseMotionCalEcho(const std::string& cal1, const std::string& cal2);
// "" when the echo matches what was sent (hard iron and field within 0.01 uT, the matrix
// within 1e-4: boards print a few decimals), else what differs.
std::string motionCalEchoMismatch(const MotionCalValues& sent, const MotionCalValues& echo);

}  // namespace imuwb::protocol
