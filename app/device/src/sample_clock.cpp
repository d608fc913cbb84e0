// SPDX-License-Identifier: GPL-3.0-or-later
#include "imuwb/device/sample_clock.h"

#include <algorithm>
#include <cmath>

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
    } else {
        if (!host_origin_) host_origin_ = host_s;
        if (index == 0 && last_read_host_ >= 0.0 && count > 0) {
            const double per_sample = (host_s - last_read_host_) / static_cast<double>(count);
            interval_s_ = interval_s_ == 0.0 ? per_sample : 0.95 * interval_s_ + 0.05 * per_sample;
        }
        if (index + 1 == count) last_read_host_ = host_s;
        t = host_s - *host_origin_ - static_cast<double>(count - 1 - index) * interval_s_;
    }
    t = std::max(t, last_ + kTick);
    if (std::isfinite(board_time_s) && last_ >= 0.0)
        interval_s_ = interval_s_ == 0.0 ? t - last_ : 0.95 * interval_s_ + 0.05 * (t - last_);
    last_ = t;
    last_host_ = host_s;
    return t;
}

}  // namespace imuwb::device
