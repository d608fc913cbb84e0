// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Xsens MTi MTData2 over Xbus (../shared/notes/reference-devices.md §3): FA | FF | 36 | LEN
// [| LENH LENL when LEN = FF] | DATA | CS, with BID + MID + LEN(s) + DATA + CS = 0 mod 256.
// DATA is packets of XDI (u16) | size (u8) | payload, big-endian; the XDI's low bits give the
// number format (float32, fixed 12.20, fixed 16.32, float64) and, for orientations, the earth
// frame (ENU, NED, NWU). Read:
//  0x1020 PacketCounter (u16: lost packets are counted from it), 0x1060 SampleTimeFine (u32,
//  10 kHz ticks: the sample's t_s), 0x2010 Quaternion (w first), 0x2030 EulerAngles (roll,
//  pitch, yaw [deg]), 0x4020 Acceleration [m/s^2], 0x8020 RateOfTurn [rad/s], 0xC020
//  MagneticField (arbitrary units normalised to the earth field: times kXsensFieldUT).
// Orientations are turned into body (the unit's sensor axes) to NED: q_NED = (0, -√½, -√½, 0)
// q_ENU, q_NED = (0, 1, 0, 0) q_NWU. A packet with acceleration and rate of turn is a sample (with
// its orientation as the reference); with an orientation only, a reference attitude. Other MIDs
// (acknowledgements, errors) are skipped whole after their checksum.

#include "imuwb/protocol/decoder.h"

namespace imuwb::protocol {

// MagneticField's arbitrary unit is normalised to the local earth field at calibration.
inline constexpr double kXsensFieldUT = kNormalisedFieldUT;

class XsensDecoder final : public Decoder {
  public:
    std::string name() const override { return "xsens"; }
    void feed(std::span<const std::uint8_t> bytes, DecodedBatch& out) override;
    std::string describe() const override;

  private:
    void message(std::span<const std::uint8_t> data, DecodedBatch& out);
    std::vector<std::uint8_t> buffer_;
    std::uint64_t other_messages_ = 0;
    std::string frame_;  // the orientation's earth frame as sent
};

}  // namespace imuwb::protocol
