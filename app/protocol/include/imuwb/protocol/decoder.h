// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// The decoders of the wire formats boards speak (docs/protocol.md). A decoder is a pure
// function of the bytes fed to it so far: no I/O, no clock, no Qt, so the same code serves a
// live port, a replay and a fuzzer. Every decoder resynchronises after garbage, never accepts a
// frame that fails its check, and counts what it drops. Units and frames on output are the
// session model's (imu_sample.h, frames.h); a board's own axes are taken as the body axes.

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "imuwb/imu_sample.h"

namespace imuwb::protocol {

struct DecodedSample {
    ImuSample sample;               // t_s = the board's clock [s], NaN when the format has none
    std::optional<Quat> reference;  // a reference attitude sent with the sample
    std::optional<std::uint32_t> sequence;
};

struct ReferenceAttitude {
    double board_time_s = 0.0;         // NaN when unknown
    Quat attitude = Quat::Identity();  // body to NED
};

// What a chunk of bytes decoded to, in arrival order within each list.
struct DecodedBatch {
    std::vector<DecodedSample> samples;
    std::vector<ReferenceAttitude> references;
    std::vector<std::string> messages;  // text a board sent: MotionCal's Cal1:/Cal2: echo lines
    void clear() {
        samples.clear();
        references.clear();
        messages.clear();
    }
    bool empty() const { return samples.empty() && references.empty() && messages.empty(); }
};

struct DecoderStats {
    std::uint64_t frames_accepted = 0;
    std::uint64_t frames_bad_checksum = 0;
    std::uint64_t frames_bad_length = 0;  // or a malformed frame: wrong size, bad field
    std::uint64_t garbage_bytes = 0;      // bytes skipped while resynchronising
    // Samples of the session's source that never arrived: by their sequence numbers, or, where
    // the format's sequence numbers every frame of a link (MAVLink), by the sample's own clock.
    std::uint64_t samples_lost = 0;
    std::uint64_t link_frames_lost = 0;       // MAVLink: gaps in the link's sequence, any message
    std::uint64_t signatures_unverified = 0;  // MAVLink 2 signed frames taken without a check
    // With a signing key (DecoderOptions::mavlink_key): frames whose signature verified, frames
    // dropped for a wrong signature, for a timestamp not after the last of their link (a replay),
    // and unsigned frames dropped.
    std::uint64_t signatures_verified = 0, signatures_bad = 0, signatures_replayed = 0,
                  frames_unsigned = 0;
    // Text formats carry no checksum: samples that look damaged (Decoder::flagImplausible) are
    // counted here; they are delivered, since a real shock can look the same.
    std::uint64_t samples_flagged = 0;
    // Reference attitudes that came with no sample (VectorNav $VNYPR/$VNQTN, an Xsens packet or
    // an x-IMU3 quaternion without IMU data at its instant): a session keeps attitudes only with
    // its samples, so these are not kept (MAVLink's are, interpolated onto the samples).
    std::uint64_t references_alone = 0;
    std::uint64_t rejected() const {
        return frames_bad_checksum + frames_bad_length + signatures_bad + signatures_replayed +
               frames_unsigned;
    }
};

// How an autopilot's correction of its readings is named (Decoder::readingsCorrectedBy), and a
// telemetry log's (flight_log_session.h): one sentence, which begins with this.
inline constexpr const char* kAutopilotCalibration = "the autopilot's stored calibration";

// A parameter of the device as its stream carried it (MAVLink PARAM_VALUE, which a ground
// station's download brings: a telemetry log holds it), or as a flight log stored it
// (flightlog::StoredParameter is this).
struct StreamParameter {
    std::string name;
    double value = 0.0;
    bool integer = false;  // an integer type in the log or on the wire; a float otherwise
};

// What a user may tell a decoder; each format reads its own fields.
struct DecoderOptions {
    std::string ascii_columns;  // ascii: a column mapping (ascii_decoder.h)
    // ascii: the longest line [characters] before the rest of it is garbage; a file's lines may
    // be longer than a port's (a logger's 60 columns).
    std::size_t ascii_max_line = 512;
    // mavlink: the vehicle (system id 1..255) whose IMU is the session's, and the IMU message
    // ("RAW_IMU", "SCALED_IMU", "SCALED_IMU2", "HIGHRES_IMU"); unset = chosen by the decoder.
    std::optional<int> mavlink_system;
    std::string mavlink_imu;
    // mavlink: the 32-byte signing key as 64 hex digits; given, only frames signed with it are
    // taken. Empty = signatures are not checked (counted as unverified).
    std::string mavlink_key;
    // motioncal: whose Raw: scale ("nxp": 8192 counts per 9.80665 m/s^2; "adafruit": per 9.8,
    // as Adafruit's sketches print it); empty = recognised from the stream.
    std::string motioncal_variant;
    // ximu3: the earth frame of its quaternion, as the device's "AHRS axes convention" setting
    // chose ("nwu", the device's default; "enu"; "ned"); empty = "nwu".
    std::string ximu3_earth;
};

// The field one arbitrary unit of a magnetometer normalised to the earth's field at its
// calibration stands for [uT] (Xsens, x-IMU3): the absolute scale is not on the wire; 50 uT is
// a mid-latitude field (a magnetometer fit and the filters need the direction, not the norm).
inline constexpr double kNormalisedFieldUT = 50.0;

class Decoder {
  public:
    virtual ~Decoder() = default;
    virtual std::string name() const = 0;
    // Appends what the bytes complete to `out`; keeps an incomplete frame for the next call.
    virtual void feed(std::span<const std::uint8_t> bytes, DecodedBatch& out) = 0;
    // At the end of the stream: what the decoder still holds (MAVLink holds samples until the
    // reference after them arrives).
    virtual void finish(DecodedBatch& /*out*/) {}
    // Samples decoded but held back (counted as frames by the protocol detection).
    virtual std::size_t pending() const { return 0; }
    // What the decoder chose and what else it saw, for the statistics; empty when nothing to say.
    virtual std::string describe() const { return {}; }
    const DecoderStats& stats() const { return stats_; }
    // The device's identity where the stream carries one (docs/protocol.md, "Board identity"):
    // "mavlink-uid:" and 16 hex digits (AUTOPILOT_VERSION's uid; "mavlink-uid2:" and 36 for its
    // uid2), "vectornav:" and the serial number (a reply to reading register 3). Always within
    // the board registry's id range (1 to 64 of A-Z a-z 0-9 . _ - :); empty until one arrives.
    const std::string& deviceIdentity() const { return device_identity_; }
    // What already corrected the readings, where the stream says so: an autopilot streams its
    // sensors corrected by its stored calibration (MAVLink: the HEARTBEAT of the IMU's sender
    // names ArduPilot or PX4), so a fit to them is a residual on top of that calibration, not
    // the board's (flightlog::loggedCorrections). Empty for readings the stream does not say were
    // corrected (a board's own raw stream).
    virtual std::string readingsCorrectedBy() const { return {}; }
    // The device's parameters the stream carried, the last value of each, by name; empty for a
    // format that carries none (MAVLink: PARAM_VALUE of the IMU source's system).
    virtual std::vector<StreamParameter> parameters() const { return {}; }

  protected:
    DecoderStats stats_;
    std::string device_identity_;
    // Counts the frames a jump from the last sequence number of `source` to `sequence` skipped
    // (modulo 2^bits); the first frame and a restart (a jump of more than half the range) count
    // nothing. `source` tells apart senders that number their frames separately.
    void countSequence(std::uint32_t sequence, int bits, std::uint32_t source = 0);
    // The frames such a jump skipped, counted nowhere (for a link-wide sequence).
    std::uint64_t sequenceGap(std::uint32_t sequence, int bits, std::uint32_t source);
    // The same by the sample's own clock [s], for a source whose sequence numbers do not count
    // its samples: a step of k nominal periods (the median of the last 32 steps) is k - 1 lost
    // samples; a step backwards or of more than a minute is a restart and counts nothing.
    void countByClock(double t_s);
    // For formats without a checksum: counts sample k - 1 as flagged when it stands out from both
    // of its neighbours, which agree with each other, by more than 1 g, 1 rad/s or 20 uT in one
    // channel (a flipped or dropped digit; a real motion moves its neighbours too, though a sharp
    // tap can be flagged: a flag counts, it does not drop the sample), or when
    // a reading lies beyond the usual sensors' ranges (50 g, 50 rad/s, 5000 uT).
    void flagImplausible(const ImuSample& sample);
    // For a sample whose frame was counted accepted: false when a reading is not finite or
    // beyond any sensor's range (imu_sample.h), and the frame is counted malformed instead. Such
    // a sample must not be delivered: it would reach the filters, and a recording whose file
    // is then refused.
    bool acceptReadings(const ImuSample& sample);

  private:
    std::map<std::uint32_t, std::uint32_t> last_sequence_;
    std::optional<double> last_clock_s_;
    std::vector<double> recent_steps_s_;  // ring of the last 32 steps
    std::size_t next_step_ = 0;
    std::vector<ImuSample> last_two_;  // for flagImplausible
};

// The formats, by name: "native", "ascii", "motioncal", "mavlink", "vectornav" (VectorNav
// ASCII, vectornav_decoder.h), "xsens" (Xsens MTData2, xsens_decoder.h), "ximu3" (x-IMU3 ASCII
// and binary, ximu3_decoder.h). A new format is a new file with a Decoder and one line in
// decoder_registry.cpp.
std::vector<std::string> decoderNames();
// What a protocol option takes: "auto" (detected from the first bytes) or a decoder's name;
// protocolChoices() lists them, "auto, native, ...".
bool isProtocolChoice(const std::string& name);
std::string protocolChoices();
// nullptr for an unknown name; throws std::invalid_argument for options out of range.
std::unique_ptr<Decoder> makeDecoder(const std::string& name, const DecoderOptions& options);
// `ascii_columns` only.
std::unique_ptr<Decoder> makeDecoder(const std::string& name, const std::string& options = {});

// Which format the first bytes of a stream are in: each decoder is fed them and the one that
// accepts the most frames (and at least two) wins; nullopt when none does.
std::optional<std::string> detectProtocol(std::span<const std::uint8_t> first_bytes);

}  // namespace imuwb::protocol
