// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// What every byte source goes through (a live port, a replay): protocol detection from the
// first bytes (or the one named), the decoder, the session clock (sample_clock.h) and the
// link's statistics. A sample's reference attitude is the one its decoder attached. Plain C++:
// the Qt side only delivers bytes with their arrival time.

#include <chrono>
#include <deque>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "imuwb/device/sample_clock.h"
#include "imuwb/protocol/decoder.h"

namespace imuwb::device {

struct StampedSample {
    ImuSample sample;  // t_s: session time [s]
    std::optional<Quat> reference;
    // The read's arrival [s since the link's first bytes, or since setHostOrigin's], host clock.
    double host_s = 0.0;
};

struct LinkStatistics {
    std::string protocol;  // empty while still detecting
    std::uint64_t bytes = 0, samples = 0;
    std::uint64_t rejected_frames = 0, garbage_bytes = 0, samples_lost = 0;
    std::uint64_t link_frames_lost = 0, signatures_unverified = 0, samples_flagged = 0;
    // With a MAVLink signing key: verified, and dropped (wrong key, replayed, unsigned): decoder.h
    std::uint64_t signatures_verified = 0, signatures_refused = 0;
    // Attitudes that came with no sample (DecoderStats::references_alone): not kept, and said in
    // `source` too. Before, they vanished without a word (a unit that sends attitude only).
    std::uint64_t references_not_kept = 0;
    std::string source;           // what the decoder chose and what else it saw (Decoder::describe)
    std::string device_identity;  // from the stream, where it carries one (Decoder::deviceIdentity)
    // What corrected the readings, where the stream says (Decoder::readingsCorrectedBy): a
    // fit to them is a residual, not the board's calibration; empty for a raw stream.
    std::string readings_corrected_by;
    // Disconnections the link reported and came back from, and their total length [s] by the
    // host clock; the bytes dropped while detecting the protocol are in garbage_bytes.
    std::uint64_t outages = 0;
    double outage_s = 0.0;
    double samples_per_s = 0.0, bytes_per_s = 0.0;  // over the last second or so
    // A board that stalls while the link stays up: the time since the last bytes (a live
    // link's up to now; the rates are 0 once it passes a second), and the longest time between
    // two arrivals [s]. Before, a stalled board's rate stayed at its last value and nothing
    // said the stream had stopped.
    double silent_s = 0.0, longest_silence_s = 0.0;
    double latency_ms_last = 0.0, latency_ms_max = 0.0;  // arrival to decode
};

class LinkPipeline {
  public:
    // `protocol` "auto" or a decoder name (decoder.h); throws std::invalid_argument otherwise.
    // `live`: host times are steady_clock (nowNs), so the decode latency is measured; a
    // replay's recorded times are not.
    explicit LinkPipeline(const std::string& protocol, const protocol::DecoderOptions& options,
                          bool live = true);
    explicit LinkPipeline(const std::string& protocol, const std::string& ascii_columns = {},
                          bool live = true);
    // `host_ns` the arrival time on a monotonic clock; decoded samples are appended to `out`.
    void feed(std::int64_t host_ns, std::span<const std::uint8_t> bytes,
              std::vector<StampedSample>& out);
    // The link went down or came back (SerialLink::stateChanged) at `host_ns`.
    void linkState(bool connected, std::int64_t host_ns);
    // The end of the stream: what the decoder still holds is appended to `out`.
    void finish(std::vector<StampedSample>& out);
    // What corrected the readings, where the stream says (Decoder::readingsCorrectedBy); empty
    // while detecting and for a raw stream.
    std::string readingsCorrectedBy() const;
    // A live pipeline's up to now (nowNs), a replay's up to its last bytes.
    LinkStatistics statistics() const;
    LinkStatistics statistics(std::int64_t now_ns) const;
    // Several devices recorded together count their host times from one instant (the session's
    // start, session_manifest.h) instead of each from its own first bytes; before the first feed.
    void setHostOrigin(std::int64_t host_ns) { origin_ns_ = host_ns; }
    // The device's clock at its first sample, and that sample's host time [s]; none before it
    // (or, for the clock, for a format without one).
    std::optional<double> deviceClockAtFirstSample() const {
        return clock_.boardClockAtFirstSample();
    }
    std::optional<double> firstSampleHostS() const { return first_sample_host_s_; }
    // The messages a board sent (MotionCal's Cal1:/Cal2: echo), oldest first; taken out.
    std::vector<std::string> takeMessages();

    static std::int64_t nowNs() {
        return std::chrono::duration_cast<std::chrono::nanoseconds>(
                   std::chrono::steady_clock::now().time_since_epoch())
            .count();
    }

  private:
    void decode(std::int64_t host_ns, std::span<const std::uint8_t> bytes,
                std::vector<StampedSample>& out);
    void take(std::int64_t host_ns, std::vector<StampedSample>& out);
    protocol::DecoderOptions options_;
    bool live_ = true;
    std::unique_ptr<protocol::Decoder> decoder_;
    std::vector<std::uint8_t> detection_;
    std::optional<std::int64_t> detection_start_ns_, origin_ns_;
    SampleClock clock_;
    std::optional<double> first_sample_host_s_;
    std::optional<std::int64_t> last_host_ns_, down_since_ns_;
    std::uint64_t detection_dropped_ = 0;
    protocol::DecodedBatch batch_;
    std::vector<std::string> messages_;
    LinkStatistics stats_;
    std::deque<std::tuple<std::int64_t, std::uint64_t, std::uint64_t>> window_;
};

}  // namespace imuwb::device
