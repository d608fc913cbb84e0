// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Session time for decoded samples. With a board clock: the board's time since its first
// sample. When that clock is not the same one any more, the session continues by the host time
// that passed since the last sample, so an outage stays a gap of its own length in the timeline.
// It is a new clock when
//   - it goes back by more than kClockJitter_s (a board reset, a new board behind the port);
//   - it goes ahead of the host's time since the last sample by more than kMaxSampleStep_s
//     (MAVLink's time_usec switching from boot to Unix time, a board with a clock far on). Not
//     by less: within a read the host's time stands still (a 1 Hz board's two lines in one
//     read, the frames a decoder held while it chose, are seconds apart by the board and 0 by
//     the host), and a board played faster than real time (`board --speed 4`, the demo's
//     --board-speed) steps 4 s a second. Held against max(kMaxBuffering_s, 1 %) of the host's
//     time, both were taken for new clocks (the review; the two-device demo then aligned its
//     reference at 10 406 ppm);
//   - after the link came back (linkReopened), it did not go on by the host's time, within
//     the same tolerance (a board plugged in with a clock just under or a little ahead of the
//     old one's).
// A board that ran on through an outage keeps its own clock (re-anchored all the same when the
// first read after it was late by more than kMaxBuffering_s, which costs that latency), and its
// bursts (a second's samples read at once) are no restart. A replay of a .raw recording has no
// link events: it sees the first two rules only. Measured before:
// the only rule was a clock back by more than a second; a board unplugged after 1.5 s and
// another opened when its clock was past 0.5 s had 200 samples 1 us apart and no outage.
//
// Without one (MotionCal, VectorNav ASCII, plain ASCII) the times are the board's regular steps,
// reconstructed from the host's arrival times: a sample cannot have been made after it arrived,
// and the board makes one every T, so sample n is at
//   t_n = n T + min over the reads r of the last kEnvelope_s (h_r - n_r T)
// (h_r a read's arrival, n_r its last sample: the lower envelope of the arrivals, which follows
// the least-delayed ones), T = the envelope's own slope over kRateWindow_s: between the
// least-delayed reads of its first and last second (samples over time, the first two seconds).
// T too large makes the envelope follow the newest read, too small lag it: T must not be biased
// by where a window's ends fall in a board's bursts. A line waits in the board's or the adapter's
// buffers, but not for long: t_n >= h - max(kMaxBuffering_s, what the rest of its read spans at T),
// so lost samples leave their gap; and a step is shorter than T (1 - kStepMargin) only where the
// arrivals demand it (nothing is later than its read). A gap with no read for max(kGap_s, 20 T)
// starts the rate's window again. Measured before: a burst of ten lines split over three reads was
// stamped 1 us apart and then one step of the whole gap (450 of 798 steps of 1 us); the filter saw
// dt = 0 (test_sample_clock).

#include <cstdint>
#include <deque>
#include <optional>
#include <utility>

namespace imuwb::device {

class SampleClock {
  public:
    // `board_time_s` NaN when the format has none; `host_s` the arrival time of the read;
    // `index_in_read` of `count_in_read` samples.
    double stamp(double board_time_s, double host_s, std::size_t index_in_read,
                 std::size_t count_in_read);
    // The board's own clock at the first sample [s]; none for a format without a clock.
    std::optional<double> boardClockAtFirstSample() const { return first_board_time_; }
    // The link went down and came back: the next sample's clock must go on by the host's time.
    void linkReopened() { reopened_ = last_ >= 0.0; }

  private:
    // The rate's window: long against the arrivals' jitter (a few ms: 0.1 % of T over 4 s).
    static constexpr double kRateWindow_s = 4.0;
    // The envelope's: longer than a board's bursts (tens of ms), short enough that a floor of
    // latency that rises (another adapter's timer) is followed within a second.
    static constexpr double kEnvelope_s = 1.0;
    // No read for max(kGap_s, 20 T) is a gap (boards that write in bursts do so every few tens
    // of ms); after one, the rate of before holds until the new window is kMinRateSpan_s long.
    static constexpr double kGap_s = 0.5;
    static constexpr double kMinRateSpan_s = 2.0 * kEnvelope_s;
    static constexpr double kRateUpdate_s = 0.1;  // T moves slowly: its slope every 0.1 s
    static constexpr double kStepMargin = 0.1;
    // USB adapters' latency timers are 1-16 ms, boards' line buffers tens of ms.
    static constexpr double kMaxBuffering_s = 0.25;
    // A board's timestamps may come a few samples out of order (taken late in a busy loop); a
    // reset's clock starts at zero, far below the last.
    static constexpr double kClockJitter_s = 0.1;
    // Crystals are 50 ppm, ceramic resonators 0.5 %, a trimmed RC oscillator 1 %.
    static constexpr double kClockRateTolerance = 0.01;
    // No IMU makes its samples less often than once a minute.
    static constexpr double kMaxSampleStep_s = 60.0;
    bool isNewBoardClock(double board_time_s, double host_s) const;
    double hostStamp(double host_s, std::size_t index, std::size_t count);
    void updateRate(double arrived);
    void updateEnvelope(double arrived);
    double offset(const std::pair<double, std::uint64_t>& read) const;
    std::optional<double> first_board_time_;
    std::optional<double> board_origin_, host_origin_;
    double last_ = -1.0;
    double last_board_ = 0.0;
    double interval_s_ = 0.0;  // mean sample interval (board clock)
    double last_host_ = 0.0;   // host time of the last sample stamped
    bool reopened_ = false;    // the link came back since the last sample
    // Without a board clock: reads within kRateWindow_s (arrival since the first, samples up to
    // and with it).
    std::deque<std::pair<double, std::uint64_t>> reads_;
    std::uint64_t host_samples_ = 0;
    double host_interval_s_ = 0.0;  // T
    double envelope_offset_s_ = 0.0;
    std::deque<std::pair<double, std::uint64_t>> envelope_;  // the reads that can be its least
    double envelope_interval_s_ = -1.0;                      // the T envelope_ was ordered at
    bool rate_from_before_gap_ = false;  // T is the one before a gap, the window still short
    double last_rate_update_s_ = -1.0;
};

}  // namespace imuwb::device
