// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Automatic still-interval detection, independent of the gyro's bias. A sample is still when
//   - the accelerometer's per-axis variance over the window around it is small: at most a
//     multiple of the quietest windows' variance (the 10th percentile, so the threshold adapts
//     to the sensor's noise);
//   - the gyro's rate, averaged over rate_window_s around it, lies within
//     max_rate_departure_radps of the turn-on bias estimate.
// The turn-on bias estimate is the rate the quiet windows (the accelerometer's and the gyro's
// windowed variance both small, by the same adaptive rule) agree on: the mode of their mean
// rates, refined by the per-axis median of the windows within max_rate_departure_radps of it.
// Comparing the raw rate with a fixed bound instead rejected every pose of a gyro that turns on
// with more than a few deg/s of bias, when cheap MEMS gyros turn on with up to +-20 deg/s
// (MPU-6050 data sheet, ZRO tolerance). The rate condition keeps a slow turn about the vertical
// out (it leaves the accelerometer unchanged). Valid while the board is still, in whatever
// orientations, for more of the quiet time than it turns at any one constant rate.
// Where there is a magnetometer, the field says whether the board turned: a window of
// field_window_s in which it turns (its means over the two halves differ by more than their
// scatter explains, chi-square over 3 axes, and by a turn faster than max_field_turn_radps
// across the field) does not vote for the turn-on bias, and a still interval whose field turns
// between its halves is dropped. It sees what the rate test cannot when the bias itself was
// voted by a constant turn (the simulated tumble, at rest only in its first seconds, gave a bias
// 4.4-4.9 deg/s off). Not per sample: a window reaching into the motion around a pose would cut
// the pose by a second at each end (the wizard's 3 s poses were lost). A board turning along
// the field's direction leaves it unchanged; a magnetometer slower than 3 readings per half
// window says nothing; a reading repeated on the next frames counts once.

#include <optional>
#include <vector>

#include "imuwb/imu_sample.h"

namespace imuwb::calib {

struct StillDetectionOptions {
    double window_s = 1.0;
    double min_duration_s = 2.0;
    // Threshold = factor * the 10th percentile of the windowed variance (at least the floor),
    // for the accelerometer and the gyro alike.
    double threshold_factor = 4.0;
    double variance_floor_mps2sq = 1e-6;
    double gyro_variance_floor_radps_sq = 1e-8;
    // 2.9 deg/s: a turn slower than this about the vertical cannot be told from a bias that
    // drifts (a warming MEMS gyro moves by 0.1-0.2 deg/s per kelvin).
    double max_rate_departure_radps = 0.05;
    // 0.1 s: long enough to average a 1 kHz gyro's sample noise well below the departure
    // bound, short enough not to cut the still intervals.
    double rate_window_s = 0.1;
    // 2.9 deg/s, the rate test's own bound: a still board's field does not turn, but a real
    // magnetometer's readings wander, and the wander is correlated (the chi-square below takes
    // it for a change). Measured over field_window_s, at rest: BROAD's 0.25 deg/s median, 0.6
    // at most; a Cube Orange on an indoor bench (px4-ulog/sample_log_small.ulg) 1.1 at most;
    // the simulated tumble's false rest turned its field at 6-9 deg/s. 0: no field test.
    double max_field_turn_radps = 0.05;
    // 2 s: the field's means over its halves; a turn's change grows with their separation while
    // the wander does not (over 1 s BROAD's reached 1.5 deg/s and the Cube's 3.5).
    double field_window_s = 2.0;
};

struct StillInterval {
    std::size_t first = 0, last = 0;  // sample indices, inclusive
    double t_begin_s = 0.0, t_end_s = 0.0;
    Vec3 mean_acc_mps2 = Vec3::Zero();
    Vec3 mean_gyro_radps = Vec3::Zero();
    Vec3 mean_mag_uT = Vec3::Zero();   // over the samples with a reading (non-zero); else zero
    double acc_variance_mps2sq = 0.0;  // mean per-axis variance inside the interval
};

struct StillDetection {
    std::vector<StillInterval> intervals;  // in time order
    // nullopt when no window was quiet (no interval then either).
    std::optional<Vec3> turn_on_bias_radps;
};

// Samples in time order at a roughly constant rate; non-finite samples are never still.
StillDetection detectStill(const std::vector<ImuSample>& samples,
                           const StillDetectionOptions& options = {});
std::vector<StillInterval> detectStillIntervals(const std::vector<ImuSample>& samples,
                                                const StillDetectionOptions& options = {});
// The interval samples[first..last] (inclusive, first <= last < samples.size()) with its
// means and variance.
StillInterval summariseStill(const std::vector<ImuSample>& samples, std::size_t first,
                             std::size_t last);
std::optional<Vec3> estimateTurnOnBias(const std::vector<ImuSample>& samples,
                                       const StillDetectionOptions& options = {});

}  // namespace imuwb::calib
