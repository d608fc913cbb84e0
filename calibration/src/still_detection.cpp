// SPDX-License-Identifier: GPL-3.0-or-later
#include "imuwb/calib/still_detection.h"

#include <algorithm>
#include <cmath>

namespace imuwb::calib {

std::vector<StillInterval> detectStillIntervals(const std::vector<ImuSample>& s,
                                                const StillDetectionOptions& o) {
    std::vector<StillInterval> out;
    const std::size_t n = s.size();
    if (n < 3) return out;
    const double dt = (s.back().t_s - s.front().t_s) / static_cast<double>(n - 1);
    if (!(dt > 0.0)) return out;
    const auto half = static_cast<std::size_t>(std::max(1.0, std::round(0.5 * o.window_s / dt)));

    // Windowed per-axis variance of the accelerometer, O(N) with prefix sums.
    std::vector<Vec3> sum(n + 1, Vec3::Zero()), sum2(n + 1, Vec3::Zero());
    for (std::size_t i = 0; i < n; ++i) {
        sum[i + 1] = sum[i] + s[i].acc_mps2;
        sum2[i + 1] = sum2[i] + s[i].acc_mps2.cwiseAbs2();
    }
    std::vector<double> variance(n);
    for (std::size_t i = 0; i < n; ++i) {
        const std::size_t a = i > half ? i - half : 0, b = std::min(n, i + half + 1);
        const double k = static_cast<double>(b - a);
        const Vec3 mean = (sum[b] - sum[a]) / k;
        variance[i] = ((sum2[b] - sum2[a]) / k - mean.cwiseAbs2()).cwiseMax(0.0).mean();
    }
    std::vector<double> sorted = variance;
    const auto p10 = sorted.begin() + static_cast<std::ptrdiff_t>(sorted.size() / 10);
    std::nth_element(sorted.begin(), p10, sorted.end());
    const double threshold = std::max(o.variance_floor_mps2sq, o.threshold_factor * *p10);

    std::size_t i = 0;
    while (i < n) {
        if (variance[i] > threshold || s[i].gyro_radps.norm() > o.max_gyro_radps) {
            ++i;
            continue;
        }
        std::size_t j = i;
        while (j + 1 < n && variance[j + 1] <= threshold &&
               s[j + 1].gyro_radps.norm() <= o.max_gyro_radps)
            ++j;
        if (s[j].t_s - s[i].t_s >= o.min_duration_s) {
            StillInterval iv;
            iv.first = i;
            iv.last = j;
            iv.t_begin_s = s[i].t_s;
            iv.t_end_s = s[j].t_s;
            const double k = static_cast<double>(j - i + 1);
            double var = 0.0;
            for (std::size_t m = i; m <= j; ++m) {
                iv.mean_acc_mps2 += s[m].acc_mps2 / k;
                iv.mean_gyro_radps += s[m].gyro_radps / k;
                iv.mean_mag_uT += s[m].mag_uT / k;
            }
            for (std::size_t m = i; m <= j; ++m)
                var += (s[m].acc_mps2 - iv.mean_acc_mps2).squaredNorm() / (3.0 * k);
            iv.acc_variance_mps2sq = var;
            out.push_back(iv);
        }
        i = j + 1;
    }
    return out;
}

}  // namespace imuwb::calib
