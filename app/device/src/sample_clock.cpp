// SPDX-License-Identifier: GPL-3.0-or-later
#include "imuwb/device/sample_clock.h"

#include <algorithm>
#include <cmath>
#include <iterator>

namespace imuwb::device {

double SampleClock::stamp(double board_time_s, double host_s, std::size_t index,
                          std::size_t count) {
    constexpr double kTick = 1e-6;
    double t;
    if (std::isfinite(board_time_s)) {
        bool new_clock = false;
        if (!board_origin_) {
            board_origin_ = first_board_time_ = board_time_s;
        } else if ((new_clock = isNewBoardClock(board_time_s, host_s))) {
            // The host says how long ago; within one read (no host time between), a step.
            const double step = std::max({host_s - last_host_, interval_s_, kTick});
            board_origin_ = board_time_s - (last_ + step);
        }
        reopened_ = false;
        last_board_ = board_time_s;
        t = board_time_s - *board_origin_;
        if (last_ >= 0.0 && !new_clock)
            interval_s_ = interval_s_ == 0.0 ? t - last_ : 0.95 * interval_s_ + 0.05 * (t - last_);
    } else {
        t = hostStamp(host_s, index, count);
    }
    t = std::max(t, last_ + kTick);
    last_ = t;
    last_host_ = host_s;
    return t;
}

bool SampleClock::isNewBoardClock(double board_time_s, double host_s) const {
    const double board_step = board_time_s - last_board_;
    const double host_step = host_s - last_host_;
    const double tolerance = std::max(kMaxBuffering_s, kClockRateTolerance * host_step);
    return board_step < -kClockJitter_s || board_step > host_step + kMaxSampleStep_s ||
           (reopened_ && std::abs(board_step - host_step) > tolerance);
}

// The offset of read r from the envelope's line at T: h_r - n_r T, n_r its last sample.
double SampleClock::offset(const std::pair<double, std::uint64_t>& read) const {
    return read.first - static_cast<double>(read.second - 1) * host_interval_s_;
}

void SampleClock::updateRate(double arrived) {
    const auto& first = reads_.front();
    const double span = arrived - first.first;
    if (span >= kMinRateSpan_s) rate_from_before_gap_ = false;
    if (span <= 0.0 || rate_from_before_gap_) return;
    if (span < kMinRateSpan_s || host_interval_s_ == 0.0) {
        // Samples over time: biased by where in a burst the window's ends fall (ten samples a
        // read apart in 100 is 10 %), the start's estimate only.
        host_interval_s_ = span / static_cast<double>(reads_.back().second - first.second);
        return;
    }
    if (arrived - last_rate_update_s_ < kRateUpdate_s) return;
    last_rate_update_s_ = arrived;
    // The slope between the least-delayed reads of the window's first and last second: each
    // is a read whose last sample arrived as soon as it was made (a burst's end), so their
    // positions in their bursts are alike and the bias above is gone.
    auto least = [&](auto begin, auto end) {
        auto best = begin;
        for (auto r = begin; r != end; ++r)
            if (offset(*r) < offset(*best)) best = r;
        return *best;
    };
    auto split = reads_.begin();
    while (split != reads_.end() && split->first - first.first < kEnvelope_s) ++split;
    auto late = reads_.begin();
    while (late != reads_.end() && arrived - late->first > kEnvelope_s) ++late;
    if (split == reads_.end() || late == reads_.begin()) return;
    const auto a = least(reads_.begin(), split), b = least(late, reads_.end());
    if (b.second > a.second && b.first > a.first)
        host_interval_s_ = (b.first - a.first) / static_cast<double>(b.second - a.second);
}

// The envelope's offset, each read's last sample made by its arrival: the least offset over
// the last kEnvelope_s, kept as a sliding minimum (a read that a later one undercuts can never
// be the least again) while T holds, and built again from the reads when T moves, since the
// offsets' order moves with it (kept across a change of T, it failed the burst test). T moves
// every kRateUpdate_s once the window is long, so the loop over a second's reads runs ten
// times a second instead of on every read (a thousand times a second at 1 kHz, one line per
// read); the stamps are the same to the bit.
void SampleClock::updateEnvelope(double arrived) {
    const auto push = [&](const std::pair<double, std::uint64_t>& read) {
        while (!envelope_.empty() && offset(envelope_.back()) >= offset(read)) envelope_.pop_back();
        envelope_.push_back(read);
    };
    if (host_interval_s_ != envelope_interval_s_ || envelope_.empty()) {
        envelope_.clear();
        envelope_interval_s_ = host_interval_s_;
        auto from = reads_.end();
        while (from != reads_.begin() && arrived - std::prev(from)->first <= kEnvelope_s) --from;
        for (auto r = from; r != reads_.end(); ++r) push(*r);
    } else {
        push(reads_.back());
    }
    while (arrived - envelope_.front().first > kEnvelope_s) envelope_.pop_front();
    envelope_offset_s_ = offset(envelope_.front());
}

double SampleClock::hostStamp(double host_s, std::size_t index, std::size_t count) {
    if (!host_origin_) host_origin_ = host_s;
    const double arrived = host_s - *host_origin_;
    if (index == 0) {
        const std::uint64_t through = host_samples_ + count;
        // A gap (an outage, a board that stopped) is no part of the rate: the window starts
        // again after it, and the rate before it is kept until the new window is long enough
        // (counted over the gap, T was inflated and the stamps fell onto the arrivals).
        if (!reads_.empty() &&
            arrived - reads_.back().first > std::max(kGap_s, 20.0 * host_interval_s_)) {
            reads_.clear();
            envelope_.clear();
            rate_from_before_gap_ = host_interval_s_ > 0.0;
        }
        while (reads_.size() > 1 && arrived - reads_[1].first >= kRateWindow_s) reads_.pop_front();
        reads_.emplace_back(arrived, through);
        updateRate(arrived);
        updateEnvelope(arrived);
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
