// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// MAVLink v1/v2 as samples and reference attitudes (mavlink.h), as autopilots send it: several
// systems and components on one link, several IMU messages, ATTITUDE at its own rate.
//
// - The session's source is one (system, component): the first that sends an IMU message, or
//   the first component of the system the user names. Other senders are counted and listed
//   (describe()), never merged.
// - Its sample message is chosen once, from its first 50 IMU frames: of the messages arriving
//   at least half as often as the most frequent, the first of HIGHRES_IMU, SCALED_IMU, RAW_IMU,
//   SCALED_IMU2 (the primary IMU before the second; float before integer); or the one the user
//   names. It is never switched afterwards.
// - RAW_IMU is read in ArduPilot's units (those of SCALED_IMU: mG, mrad/s, mgauss).
// - ATTITUDE / ATTITUDE_QUATERNION of the same system (the source's component first) are the
//   reference trace (NED, FRD as frames.h), attached to each sample by the autopilot's own time:
//   slerped between the references either side of the sample's time. A sample waits for the
//   reference after it, at most 0.5 s of board time; when the two clocks are not comparable
//   (an IMU stamped in UNIX time), the last reference received before the sample is taken.
// - Lost samples are counted by the chosen message's own clock (Decoder::countByClock); the
//   link's sequence numbers, which number every message of a sender, give link_frames_lost.
// - A message this build does not know is skipped by its length only when the stream is in
//   step and the skip lands on a start byte; otherwise only its start byte is skipped, so
//   that a damaged header cannot swallow the good frame after it.
// - Signing: without a key, signed frames are taken and counted as unverified. With the user's
//   key, a frame is taken only when it is signed, its signature is the key's and its timestamp
//   is after the last one of its (system, component, link) (mavlink.io "Message Signing":
//   "Accepting Signed Packets"); the others are dropped whole and counted by reason.

#include <deque>
#include <map>

#include "imuwb/protocol/decoder.h"
#include "imuwb/protocol/mavlink.h"

namespace imuwb::protocol {

class MavlinkDecoder final : public Decoder {
  public:
    // Throws std::invalid_argument for a system outside 1..255, an unknown IMU message name or a
    // key that is not 64 hex digits.
    explicit MavlinkDecoder(const DecoderOptions& options = {});
    std::string name() const override { return "mavlink"; }
    void feed(std::span<const std::uint8_t> bytes, DecodedBatch& out) override;
    void finish(DecodedBatch& out) override;
    std::size_t pending() const override { return choosing_.size() + held_.size(); }
    std::string describe() const override;
    std::string readingsCorrectedBy() const override;
    std::vector<StreamParameter> parameters() const override;

  private:
    using Sender = std::uint16_t;  // system << 8 | component
    // Tries to take one frame at the read position; false when more bytes are needed.
    bool step(DecodedBatch& out);
    // With a key: whether the whole frame `f` of `total` bytes may be taken (counts why not).
    bool authentic(const std::uint8_t* f, std::size_t total, bool signed_frame, Sender sender);
    void message(Sender sender, std::uint32_t id, std::vector<std::uint8_t>& payload,
                 DecodedBatch& out);
    void imu(Sender sender, std::uint32_t id, const DecodedSample& d, DecodedBatch& out);
    void identity(Sender sender, const std::vector<std::uint8_t>& payload);
    void reference(Sender sender, std::uint32_t id, const ReferenceAttitude& r, DecodedBatch& out);
    void choose(DecodedBatch& out);
    void accept(const DecodedSample& d, DecodedBatch& out);
    // Attaches references to the held samples that have the one after them (all with `all`).
    void release(DecodedBatch& out, bool all);

    std::vector<std::uint8_t> buffer_;
    std::size_t read_ = 0;
    bool in_sync_ = false;
    std::optional<int> wanted_system_;
    std::optional<std::uint32_t> wanted_imu_;
    std::optional<mavlink::SigningKey> key_;
    std::map<std::uint32_t, std::uint64_t> last_timestamp_;  // by sender << 8 | link id
    std::optional<Sender> source_;
    std::optional<std::uint32_t> imu_message_;
    std::vector<std::pair<std::uint32_t, DecodedSample>> choosing_;
    std::optional<Sender> reference_sender_;
    std::optional<std::uint32_t> reference_message_;
    std::deque<ReferenceAttitude> references_;  // in time order, the last few
    std::deque<DecodedSample> held_;
    std::optional<bool> clocks_comparable_;
    std::map<Sender, std::map<std::uint32_t, std::uint64_t>> imu_frames_;  // by sender, message
    std::map<Sender, std::uint8_t> autopilot_;  // HEARTBEAT's MAV_AUTOPILOT, by sender
    // PARAM_VALUE by sender, then name: the value field's 4 bytes and MAV_PARAM_TYPE.
    struct WireParameter {
        std::uint32_t bits = 0;
        std::uint8_t type = 0;
    };
    std::map<Sender, std::map<std::string, WireParameter>> parameters_;
};

}  // namespace imuwb::protocol
