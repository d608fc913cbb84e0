// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Automatic still-interval detection: the variance of the accelerometer over a sliding window,
// with the threshold chosen from the data (a multiple of the quietest windows' variance, so it
// adapts to the sensor's noise), and the gyro rate bounded.

#include <vector>

#include "imuwb/imu_sample.h"

namespace imuwb::calib {

struct StillDetectionOptions {
    double window_s = 1.0;
    double min_duration_s = 2.0;
    // Threshold = factor * the 10th percentile of the windowed variance (at least floor).
    double threshold_factor = 4.0;
    double variance_floor_mps2sq = 1e-6;
    double max_gyro_radps = 0.1;  // 5.7 deg/s: a board turning slowly is not still
};

struct StillInterval {
    std::size_t first = 0, last = 0;  // sample indices, inclusive
    double t_begin_s = 0.0, t_end_s = 0.0;
    Vec3 mean_acc_mps2 = Vec3::Zero();
    Vec3 mean_gyro_radps = Vec3::Zero();
    Vec3 mean_mag_uT = Vec3::Zero();
    double acc_variance_mps2sq = 0.0;  // mean per-axis variance inside the interval
};

std::vector<StillInterval> detectStillIntervals(const std::vector<ImuSample>& samples,
                                                const StillDetectionOptions& options = {});

}  // namespace imuwb::calib
