// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// VectorNav ASCII output (VN-100 user manual UM001; ../shared/notes/reference-devices.md §1):
// "$VN" + type + "," + fields + "*" + check + CR LF. The check is the XOR of every byte between
// "$" and "*" as 2 hex digits, or, with register 30's SerialChecksum = 2, CRC-16/XMODEM over the
// same bytes as 4 hex digits; a line whose check fails is dropped. "*XX" (error detection off)
// is taken unchecked and counted (frames_unchecked).
//  $VNYPR  yaw, pitch, roll [deg]                               -> a reference attitude
//  $VNQTN  q0..q3 (q3 the scalar)                               -> a reference attitude
//  $VNYMR  yaw, pitch, roll, mag [gauss], acc [m/s^2], gyro [rad/s] -> a sample with its attitude
//  $VNQMR  q0..q3, mag, acc, gyro                               -> a sample with its attitude
//  $VNIMU  mag, acc, gyro, temperature [C], pressure [kPa]      -> a sample (register 54)
// Attitudes are body (the unit's axes) to NED: YPR a 3-2-1 sequence, the quaternion
// (x, y, z, w) = (q0, q1, q2, q3), both as the manual's §4.7.2 defines them. Other $VN lines
// (register replies) are passed on as messages. ASCII output has no clock: t_s is NaN and the
// link stamps the samples on arrival.

#include "imuwb/protocol/decoder.h"
#include "line_splitter.h"

namespace imuwb::protocol {

// The 8-bit XOR and the 16-bit CRC of VectorNav's ASCII lines (over the bytes between $ and *).
std::uint8_t vectorNavChecksum8(std::string_view body);
std::uint16_t vectorNavCrc16(std::string_view body);

class VectorNavDecoder final : public Decoder {
  public:
    std::string name() const override { return "vectornav"; }
    void feed(std::span<const std::uint8_t> bytes, DecodedBatch& out) override;
    std::string describe() const override;

  private:
    void line(const std::string& text, DecodedBatch& out);
    LineSplitter lines_{256};
    std::vector<double> fields_;
    std::uint64_t unchecked_ = 0;
    std::string last_type_;
};

}  // namespace imuwb::protocol
