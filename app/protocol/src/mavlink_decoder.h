// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// MAVLink v1/v2 as samples and reference attitudes (mavlink.h). Samples come from the first of
// RAW_IMU, SCALED_IMU, SCALED_IMU2, HIGHRES_IMU seen (an autopilot sending several would
// otherwise give each reading twice); RAW_IMU is read in ArduPilot's units (those of
// SCALED_IMU: mG, mrad/s, mgauss). ATTITUDE and ATTITUDE_QUATERNION become the reference trace
// (NED, FRD as frames.h). Messages this build does not know are skipped by their length when the
// stream is in step (the previous frame was good and this one follows it), otherwise only
// their start byte is, so that garbage cannot swallow the good frames after it. Sequence gaps
// per (system, component) count as lost messages.

#include "imuwb/protocol/decoder.h"

namespace imuwb::protocol {

class MavlinkDecoder final : public Decoder {
  public:
    std::string name() const override { return "mavlink"; }
    void feed(std::span<const std::uint8_t> bytes, DecodedBatch& out) override;

  private:
    // Tries to take one frame at the read position; false when more bytes are needed.
    bool step(DecodedBatch& out);
    void message(std::uint32_t id, std::vector<std::uint8_t>& payload, DecodedBatch& out);
    std::vector<std::uint8_t> buffer_;
    std::size_t read_ = 0;
    bool in_sync_ = false;
    std::optional<std::uint32_t> sample_source_;
};

}  // namespace imuwb::protocol
