// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Session time for decoded samples. With a board clock: the board's time since its first
// sample; when the clock jumps back by more than a second (a board reset, a new board behind the
// same port after an unplug) the session continues by the host time that passed since the last
// sample, so an outage stays a gap of its own length in the timeline. Without one (MotionCal, plain
// ASCII): the host arrival time, with the samples that arrived in one read spread back from it at
// the measured mean interval (a serial read returns several lines at once; equal stamps would give
// a filter dt = 0).

#include <cstdint>
#include <optional>

namespace imuwb::device {

class SampleClock {
  public:
    // `board_time_s` NaN when the format has none; `host_s` the arrival time of the read;
    // `index_in_read` of `count_in_read` samples.
    double stamp(double board_time_s, double host_s, std::size_t index_in_read,
                 std::size_t count_in_read);
    // The board's own clock at the first sample [s]; none for a format without a clock.
    std::optional<double> boardClockAtFirstSample() const { return first_board_time_; }

  private:
    std::optional<double> first_board_time_;
    std::optional<double> board_origin_, host_origin_;
    double last_ = -1.0;
    double last_board_ = 0.0;
    double interval_s_ = 0.0;  // mean sample interval on the host clock
    double last_read_host_ = -1.0;
    double last_host_ = 0.0;  // host time of the last sample stamped
};

}  // namespace imuwb::device
