// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// The clock of a reference device against the board's (issue 16, point 3), from their angular
// rates alone. The magnitude |omega| does not depend on how the two are mounted, so the clock is
// found before the mounting (mounting_alignment.h) and without it, then again with it: in windows
// of the common span, the lag that maximises the normalised cross-correlation of |omega|_board(t)
// and |omega|_reference(t + lag) (both resampled on a 2 ms grid, the peak refined by a parabola
// through its three neighbours); then t_reference = t_board + offset + drift (t_board - t0)
// by least squares over the windows' lags. A reference that sends no gyro gives its rates from
// its attitudes (ratesFromAttitudes).

#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "imuwb/frames.h"

namespace imuwb::calib {

// Body angular rates of one device on its own clock, in time order.
struct RateSeries {
    std::vector<double> t_s;
    std::vector<Vec3> rate_radps;
};

// The series' rate at t by linear interpolation; nullopt outside it.
std::optional<Vec3> rateAt(const RateSeries& series, double t_s);

// omega = 2 Im(conj(q_k) q_k+1) / dt between successive attitudes (frames.h's convention),
// stamped at the midpoints.
RateSeries ratesFromAttitudes(const std::vector<double>& t_s, const std::vector<Quat>& attitude);

// A gyro's samples as a rate series. Each sample is the mean rate over the interval that ends at
// it (frames.h: the filters integrate it over that interval by a zero-order hold), so it is
// stamped at the interval's midpoint, t_k - (t_k - t_k-1) / 2. Stamped at t_k, two devices at
// different rates come out apart by half the difference of their intervals (2.5 ms for 200 Hz
// against 100 Hz). After a gap (an interval over 1.5 times the median: samples lost on the way)
// the device still averaged over one of its own intervals, so the median is taken; the first
// sample gets the median too.
RateSeries ratesFromGyro(const std::vector<double>& t_s, const std::vector<Vec3>& gyro_radps);

struct ClockAlignmentOptions {
    double window_s = 10.0;            // each window's length
    double max_lag_s = 1.0;            // lags searched: +- this
    double min_rate_std_radps = 0.05;  // a window with less motion than this is not used
    double min_correlation = 0.8;      // nor one whose peak is lower
};

struct ClockAlignment {
    double t0_s = 0.0;  // board time the offset refers to (the first window's centre)
    double offset_s = 0.0, offset_sigma_s = 0.0;
    double drift = 0.0, drift_sigma = 0.0;  // s per s (1e-6 = 1 ppm)
    std::size_t windows_used = 0, windows = 0;
    double referenceTime(double board_t_s) const {
        return board_t_s + offset_s + drift * (board_t_s - t0_s);
    }
};

// The alignment, or why there is none: too short a common span, too little motion in the
// windows (with the largest rate spread seen), or no clear correlation peak.
// With `reference_to_board` (mounting_alignment.h) the rate vectors are correlated, the
// reference's turned into the board's axes: their components change far more than the norm, so
// the peak is much sharper; alignReference() runs norm, mounting, vectors, mounting.
std::variant<ClockAlignment, std::string> estimateClockAlignment(
    const RateSeries& board, const RateSeries& reference, const ClockAlignmentOptions& options = {},
    const std::optional<Quat>& reference_to_board = std::nullopt);

}  // namespace imuwb::calib
