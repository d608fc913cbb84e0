// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// A sample on the wire in each format the decoders read: what the simulated board sends, and
// what the tests check the decoders against. The native frame is the firmware's own encoder
// (resources/firmware/imuwb_frame.c).

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "imuwb/imu_sample.h"
#include "imuwb/protocol/mavlink.h"

namespace imuwb::protocol {

struct WireSample {
    ImuSample sample;               // t_s: the board's clock [s]
    std::optional<Quat> reference;  // sent where the format can carry it
    std::uint32_t sequence = 0;
    // mavlink: every frame signed with this key (mavlink.h), link 0, the timestamp from the
    // sample's time (10 us units from a fixed start, +1 per frame of the sample).
    std::optional<mavlink::SigningKey> mavlink_key;
    // The board's serial number (1 to 16 hex digits), sent with the HEARTBEAT as
    // AUTOPILOT_VERSION's uid (mavlink), every 100th sample as the reply to reading register 3,
    // $VNRRG,03,<serial> (vectornav) or as a ping response (ximu3); the other formats carry
    // none. Empty: not sent.
    std::string serial_number;
    // mavlink: the HEARTBEAT's autopilot (mavlink::Autopilot; ArduPilot's and PX4's streams are
    // corrected by their stored calibration, a generic one's, a board's own firmware, are not).
    std::uint8_t mavlink_autopilot = mavlink::kAutopilotGeneric;
};

// Throws std::invalid_argument for an unknown format. mavlink: HIGHRES_IMU and, with a
// reference, ATTITUDE_QUATERNION, v2, plus a HEARTBEAT every 100th sample; motioncal: a Raw:
// line (CR LF); ascii: "t_s,ax,...,mz" lines (LF) after a header the first time; vectornav:
// $VNQMR with a reference, $VNIMU without (8-bit checksum, CR LF); xsens: an MTData2 message
// (counter, sample time, the quaternion in ENU with a reference, acc, gyro, mag; float32);
// ximu3: binary messages, T (with a temperature), M (with a field), I, and Q in NWU with a
// reference.
std::vector<std::uint8_t> encodeSample(const std::string& format, const WireSample& sample);
// The ascii format's header line.
std::string asciiHeaderLine();

}  // namespace imuwb::protocol
