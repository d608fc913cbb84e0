// SPDX-License-Identifier: GPL-3.0-or-later
#include "imuwb/device/sample_clock.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace imuwb::device {

double SampleClock::stamp(double board_time_s, double host_s, std::size_t index,
                          std::size_t count) {
    constexpr double kTick = 1e-6;
    double t;
    if (std::isfinite(board_time_s)) {
        if (!board_origin_) board_origin_ = first_board_time_ = board_time_s;
        if (board_time_s < last_board_ - 1.0)  // the board restarted: the host says how long ago
            board_origin_ = board_time_s - (last_ + std::max(host_s - last_host_, interval_s_));
        last_board_ = board_time_s;
        t = board_time_s - *board_origin_;
        if (last_ >= 0.0)
            interval_s_ = interval_s_ == 0.0 ? t - last_ : 0.95 * interval_s_ + 0.05 * (t - last_);
    } else {
        t = hostStamp(host_s, index, count);
    }
    t = std::max(t, last_ + kTick);
    last_ = t;
    last_host_ = host_s;
    return t;
}

double SampleClock::hostStamp(double host_s, std::size_t index, std::size_t count) {
    if (!host_origin_) host_origin_ = host_s;
    const double arrived = host_s - *host_origin_;
    if (index == 0) {
        const std::uint64_t through = host_samples_ + count;
        while (reads_.size() > 1 && arrived - reads_[1].first >= kRateWindow_s) reads_.pop_front();
        if (!reads_.empty() && arrived > reads_.front().first)
            host_interval_s_ = (arrived - reads_.front().first) /
                               static_cast<double>(through - reads_.front().second);
        reads_.emplace_back(arrived, through);
        // The envelope's offset: each read's last sample was made by its arrival.
        envelope_offset_s_ = std::numeric_limits<double>::infinity();
        for (auto r = reads_.rbegin(); r != reads_.rend() && arrived - r->first <= kEnvelope_s; ++r)
            envelope_offset_s_ =
                std::min(envelope_offset_s_,
                         r->first - static_cast<double>(r->second - 1) * host_interval_s_);
    }
    const double n = static_cast<double>(host_samples_++);
    const double on_envelope = envelope_offset_s_ + n * host_interval_s_;
    const double still_in_read = static_cast<double>(count - 1 - index) * host_interval_s_;
    // A faster arrival lowers the envelope: the steps shorten by kStepMargin until it is met,
    // rather than a few stamps piling up 1 us apart; but nothing is later than its arrival.
    const double step_floor = last_ < 0.0 ? 0.0 : last_ + (1.0 - kStepMargin) * host_interval_s_;
    return std::min(arrived, std::max({on_envelope, step_floor,
                                       arrived - std::max(kMaxBuffering_s, still_in_read)}));
}

}  // namespace imuwb::device
