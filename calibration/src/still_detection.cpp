// SPDX-License-Identifier: GPL-3.0-or-later
#include "imuwb/calib/still_detection.h"

#include <algorithm>
#include <cmath>

#include "fit_statistics.h"

namespace imuwb::calib {

namespace {

// At most this many quiet windows vote for the turn-on bias (the vote is quadratic in them).
constexpr std::size_t kMaxBiasVoters = 2000;
// The field's change between a window's halves counts as a turn beyond this chi-square of 3
// degrees of freedom against the halves' own scatter (p ~ 2e-5 for noise alone).
constexpr double kFieldTurnChiSquare = 25.0;
// A window's half needs this many magnetometer readings to say anything (a flight log's 2 Hz
// magnetometer says nothing about a 1 s window).
constexpr std::size_t kMinFieldReadings = 3;

// Mean and mean per-axis variance of one quantity over windows, O(N) with prefix sums.
class WindowStatistics {
  public:
    void add(const Vec3& v) {
        sum_.push_back(sum_.back() + v);
        sum2_.push_back(sum2_.back() + v.cwiseAbs2());
    }
    Vec3 mean(std::size_t a, std::size_t b) const {
        return (sum_[b] - sum_[a]) / static_cast<double>(b - a);
    }
    double variance(std::size_t a, std::size_t b) const {
        const Vec3 m = mean(a, b);
        return ((sum2_[b] - sum2_[a]) / static_cast<double>(b - a) - m.cwiseAbs2())
            .cwiseMax(0.0)
            .mean();
    }

  private:
    std::vector<Vec3> sum_{Vec3::Zero()}, sum2_{Vec3::Zero()};
};

// The magnetometer's readings (zero: none) as prefix sums, to ask of any window whether the
// field turned in it: the board turned, whatever its gyro says (still_detection.h).
class FieldTurn {
  public:
    // A reading is a new value: a stream that repeats a slower magnetometer's last reading on
    // every frame (native, MAVLink) would otherwise count each copy as evidence.
    void add(const Vec3& m) {
        const bool reading = m != Vec3::Zero() && m.allFinite() && m != last_;  // zero: none
        if (reading) last_ = m;
        count_.push_back(count_.back() + reading);
        const Vec3 x = reading ? m : Vec3::Zero();
        sum_.push_back(sum_.back() + x);
        sum2_.push_back(sum2_.back() + x.cwiseAbs2());
    }
    // Whether the field's mean over [mid, b) differs from that over [a, mid) by more than its
    // scatter explains and by a turn faster than `max_rate_radps` over `separation_s` (the
    // rate of a turn across the field: |dm/dt| = |w x m| <= |w| |m|).
    bool turned(std::size_t a, std::size_t mid, std::size_t b, double separation_s,
                double max_rate_radps) const {
        const std::size_t n1 = count_[mid] - count_[a], n2 = count_[b] - count_[mid];
        if (n1 < kMinFieldReadings || n2 < kMinFieldReadings) return false;
        const auto k1 = static_cast<double>(n1), k2 = static_cast<double>(n2);
        const Vec3 m1 = (sum_[mid] - sum_[a]) / k1;
        const Vec3 m2 = (sum_[b] - sum_[mid]) / k2;
        // The sample variances (n - 1): with few readings the plain ones read low.
        const Vec3 v1 =
            ((sum2_[mid] - sum2_[a]) / k1 - m1.cwiseAbs2()).cwiseMax(0.0) * (k1 / (k1 - 1.0));
        const Vec3 v2 =
            ((sum2_[b] - sum2_[mid]) / k2 - m2.cwiseAbs2()).cwiseMax(0.0) * (k2 / (k2 - 1.0));
        const Vec3 change = m2 - m1;
        const double norm = 0.5 * (m1 + m2).norm();
        if (!(change.norm() > max_rate_radps * separation_s * norm)) return false;
        const Vec3 spread = v1 / k1 + v2 / k2;
        double chi2 = 0.0;
        for (int k = 0; k < 3; ++k) chi2 += change(k) * change(k) / std::max(spread(k), 1e-300);
        return chi2 > kFieldTurnChiSquare;
    }

  private:
    std::vector<std::size_t> count_{0};
    Vec3 last_ = Vec3::Zero();
    std::vector<Vec3> sum_{Vec3::Zero()}, sum2_{Vec3::Zero()};
};

double adaptiveThreshold(std::vector<double> variance, double factor, double floor) {
    const auto p10 = variance.begin() + static_cast<std::ptrdiff_t>(variance.size() / 10);
    std::nth_element(variance.begin(), p10, variance.end());
    return std::max(floor, factor * *p10);
}

// The rate most quiet windows agree on (see the header).
std::optional<Vec3> turnOnBias(const std::vector<Vec3>& quiet_rates, double tolerance) {
    if (quiet_rates.empty()) return std::nullopt;
    std::size_t best = 0, best_votes = 0;
    for (std::size_t i = 0; i < quiet_rates.size(); ++i) {
        std::size_t votes = 0;
        for (const Vec3& r : quiet_rates) votes += (r - quiet_rates[i]).norm() <= tolerance;
        if (votes > best_votes) best = i, best_votes = votes;
    }
    Vec3 median;
    std::vector<double> axis;
    for (int k = 0; k < 3; ++k) {
        axis.clear();
        for (const Vec3& r : quiet_rates)
            if ((r - quiet_rates[best]).norm() <= tolerance) axis.push_back(r(k));
        const auto mid = axis.begin() + static_cast<std::ptrdiff_t>(axis.size() / 2);
        std::nth_element(axis.begin(), mid, axis.end());
        median(k) = *mid;
    }
    return median;
}

}  // namespace

StillDetection detectStill(const std::vector<ImuSample>& s, const StillDetectionOptions& o) {
    StillDetection out;
    const std::size_t n = s.size();
    if (n < 3) return out;
    // The median step, not the mean: a gap in the times (a board that stopped sending, two
    // files joined) made the mean 13 times the real step and the windows as many times short.
    // Steps under 10 us are left out: a board clock coarser than its rate has its ties broken
    // by 1 us (SampleClock), and those would make the median 1 us.
    constexpr double kMinStep_s = 1e-5;
    std::vector<double> steps;
    steps.reserve(n - 1);
    for (std::size_t i = 0; i + 1 < n; ++i)
        if (s[i + 1].t_s - s[i].t_s > kMinStep_s) steps.push_back(s[i + 1].t_s - s[i].t_s);
    const double dt = steps.empty() ? (s.back().t_s - s.front().t_s) / static_cast<double>(n - 1)
                                    : median(std::move(steps));
    if (!(dt > 0.0)) return out;
    // A step this many times the usual one, and over 0.1 s, is a gap: nothing is known of what
    // the board did in it, so no rest spans it (a few samples lost to a USB hiccup are not one).
    constexpr double kGapSteps = 5.0, kMinGap_s = 0.1;
    const double gap_s = std::max(kGapSteps * dt, kMinGap_s);
    auto gap_after = [&](std::size_t i) { return s[i + 1].t_s - s[i].t_s > gap_s; };
    const auto half = static_cast<std::size_t>(std::max(1.0, std::round(0.5 * o.window_s / dt)));
    const auto half_rate =
        static_cast<std::size_t>(std::max(0.0, std::round(0.5 * o.rate_window_s / dt)));
    const auto half_field =
        static_cast<std::size_t>(std::max(1.0, std::round(0.5 * o.field_window_s / dt)));

    WindowStatistics acc, gyro;
    FieldTurn field;
    std::vector<std::size_t> bad(n + 1, 0);  // prefix count of non-finite samples
    for (std::size_t i = 0; i < n; ++i) {
        const bool finite = s[i].acc_mps2.allFinite() && s[i].gyro_radps.allFinite();
        acc.add(finite ? s[i].acc_mps2 : Vec3::Zero());
        gyro.add(finite ? s[i].gyro_radps : Vec3::Zero());
        field.add(s[i].mag_uT);
        bad[i + 1] = bad[i] + !finite;
    }
    std::vector<double> acc_variance(n), gyro_variance(n);
    std::vector<Vec3> gyro_mean(n), rate(n);
    std::vector<bool> finite_window(n);
    for (std::size_t i = 0; i < n; ++i) {
        const std::size_t a = i > half ? i - half : 0, b = std::min(n, i + half + 1);
        finite_window[i] = bad[b] == bad[a];
        acc_variance[i] = acc.variance(a, b);
        gyro_variance[i] = gyro.variance(a, b);
        gyro_mean[i] = gyro.mean(a, b);
        rate[i] = gyro.mean(i > half_rate ? i - half_rate : 0, std::min(n, i + half_rate + 1));
    }
    const double acc_threshold =
        adaptiveThreshold(acc_variance, o.threshold_factor, o.variance_floor_mps2sq);
    const double gyro_threshold =
        adaptiveThreshold(gyro_variance, o.threshold_factor, o.gyro_variance_floor_radps_sq);
    // A window in which the field turns is no rest, however steady the gyro and the
    // accelerometer (a constant turn about the vertical): it does not vote for the turn-on bias.
    // Only whole windows: at the data's ends one half would be a few samples. A window that
    // reaches into the motion before or after a pose turns too; losing its vote costs nothing.
    auto turning = [&](std::size_t i) {
        return o.max_field_turn_radps > 0.0 && i >= half_field && i + half_field < n &&
               field.turned(i - half_field, i, i + half_field + 1,
                            static_cast<double>(half_field) * dt, o.max_field_turn_radps);
    };
    auto quiet = [&](std::size_t i) {
        return finite_window[i] && acc_variance[i] <= acc_threshold &&
               gyro_variance[i] <= gyro_threshold && !turning(i);
    };

    std::vector<std::size_t> quiet_windows;
    for (std::size_t i = 0; i < n; i += half)
        if (quiet(i)) quiet_windows.push_back(i);
    const std::size_t stride = quiet_windows.size() / kMaxBiasVoters + 1;
    std::vector<Vec3> voters;
    for (std::size_t k = 0; k < quiet_windows.size(); k += stride)
        voters.push_back(gyro_mean[quiet_windows[k]]);
    out.turn_on_bias_radps = turnOnBias(voters, o.max_rate_departure_radps);
    if (!out.turn_on_bias_radps) return out;
    const Vec3 bias = *out.turn_on_bias_radps;
    auto still = [&](std::size_t i) {
        return finite_window[i] && acc_variance[i] <= acc_threshold &&
               (rate[i] - bias).norm() <= o.max_rate_departure_radps;
    };

    std::size_t i = 0;
    while (i < n) {
        if (!still(i)) {
            ++i;
            continue;
        }
        std::size_t j = i;
        while (j + 1 < n && !gap_after(j) && still(j + 1)) ++j;
        // The interval's own field, its first half against its second: a turn the rate test
        // let through (its bias voted by turning windows, with no rest to outvote them).
        const std::size_t mid = i + (j + 1 - i) / 2;
        const bool field_turned =
            o.max_field_turn_radps > 0.0 &&
            field.turned(i, mid, j + 1, 0.5 * (s[j].t_s - s[i].t_s), o.max_field_turn_radps);
        if (s[j].t_s - s[i].t_s >= o.min_duration_s && !field_turned)
            out.intervals.push_back(summariseStill(s, i, j));
        i = j + 1;
    }
    return out;
}

StillInterval summariseStill(const std::vector<ImuSample>& s, std::size_t first, std::size_t last) {
    StillInterval iv;
    iv.first = first;
    iv.last = last;
    iv.t_begin_s = s[first].t_s;
    iv.t_end_s = s[last].t_s;
    const double k = static_cast<double>(last - first + 1);
    std::size_t mag_readings = 0;
    for (std::size_t m = first; m <= last; ++m) {
        iv.mean_acc_mps2 += s[m].acc_mps2 / k;
        iv.mean_gyro_radps += s[m].gyro_radps / k;
        if (s[m].hasMagnetometerReading()) {
            iv.mean_mag_uT += s[m].mag_uT;
            ++mag_readings;
        }
    }
    if (mag_readings > 0) iv.mean_mag_uT /= static_cast<double>(mag_readings);
    double var = 0.0;
    for (std::size_t m = first; m <= last; ++m)
        var += (s[m].acc_mps2 - iv.mean_acc_mps2).squaredNorm() / (3.0 * k);
    iv.acc_variance_mps2sq = var;
    return iv;
}

std::vector<StillInterval> detectStillIntervals(const std::vector<ImuSample>& samples,
                                                const StillDetectionOptions& options) {
    return detectStill(samples, options).intervals;
}

std::optional<Vec3> estimateTurnOnBias(const std::vector<ImuSample>& samples,
                                       const StillDetectionOptions& options) {
    return detectStill(samples, options).turn_on_bias_radps;
}

}  // namespace imuwb::calib
