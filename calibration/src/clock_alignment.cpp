// SPDX-License-Identifier: GPL-3.0-or-later
#include "imuwb/calib/clock_alignment.h"

#include "fit_statistics.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace imuwb::calib {

namespace {
constexpr double kGrid_s = 0.002;

// The lags searched, +- this many grid steps (rounded: 1.0 / 0.002 may truncate to 499).
int lagSteps(const ClockAlignmentOptions& o) {
    return static_cast<int>(std::lround(o.max_lag_s / kGrid_s));
}

// What is correlated at t (linear interpolation; nullopt outside the series): with no mounting
// (rotation) known, |omega| in the first component (the others 0); with one, the rate vector
// turned by it, whose components change far more than its norm (a tumble's |omega| is nearly
// constant: its correlation peak was seconds wide, the lag 2.5 ms off).
std::optional<Vec3> featureAt(const RateSeries& s, double t, const std::optional<Quat>& turn) {
    const auto v = rateAt(s, t);
    if (!v) return std::nullopt;
    if (!turn) return Vec3(v->norm(), 0.0, 0.0);
    return *turn * *v;
}

struct WindowLag {
    double centre_s, lag_s, curvature_sigma_s;
};

// The lag of one window [from, from + length) of board time, or why none.
std::variant<WindowLag, std::string> windowLag(const RateSeries& board, const RateSeries& ref,
                                               double from, double length,
                                               const ClockAlignmentOptions& o,
                                               const std::optional<Quat>& mounting) {
    const int n = static_cast<int>(length / kGrid_s);
    const int max_lag = lagSteps(o);
    // The board's rates as they are (in its own axes) when the reference's are turned into them.
    const std::optional<Quat> board_turn =
        mounting ? std::optional<Quat>(Quat::Identity()) : std::nullopt;
    std::vector<Vec3> b(static_cast<std::size_t>(n));
    for (int k = 0; k < n; ++k) {
        const auto v = featureAt(board, from + k * kGrid_s, board_turn);
        if (!v) return std::string("outside the board's data");
        b[static_cast<std::size_t>(k)] = *v;
    }
    Vec3 mean = Vec3::Zero();
    for (const Vec3& v : b) mean += v;
    mean /= n;
    double var = 0.0;
    for (Vec3& v : b) {
        v -= mean;
        var += v.squaredNorm();
    }
    const double rate_std = std::sqrt(var / n);
    if (rate_std < o.min_rate_std_radps) {
        char why[96];
        std::snprintf(why, sizeof why, "too little motion (|omega| spread %.3f rad/s)", rate_std);
        return std::string(why);
    }
    // The reference on the same grid over the window widened by the lags searched.
    std::vector<Vec3> r(static_cast<std::size_t>(n + 2 * max_lag));
    for (int k = 0; k < n + 2 * max_lag; ++k) {
        const auto v = featureAt(ref, from + (k - max_lag) * kGrid_s, mounting);
        if (!v) return std::string("outside the reference's data");
        r[static_cast<std::size_t>(k)] = *v;
    }
    std::vector<double> score(static_cast<std::size_t>(2 * max_lag + 1));
    for (int lag = -max_lag; lag <= max_lag; ++lag) {
        const auto* seg = r.data() + (lag + max_lag);
        Vec3 m = Vec3::Zero();
        for (int k = 0; k < n; ++k) m += seg[k];
        m /= n;
        double cross = 0.0, rr = 0.0;
        for (int k = 0; k < n; ++k) {
            const Vec3 d = seg[k] - m;
            cross += b[static_cast<std::size_t>(k)].dot(d);
            rr += d.squaredNorm();
        }
        score[static_cast<std::size_t>(lag + max_lag)] =
            rr > 0.0 ? cross / std::sqrt(var * rr) : 0.0;
    }
    const auto best =
        static_cast<int>(std::max_element(score.begin(), score.end()) - score.begin());
    const double peak = score[static_cast<std::size_t>(best)];
    if (peak < o.min_correlation) {
        char why[96];
        std::snprintf(why, sizeof why, "no clear correlation peak (%.2f)", peak);
        return std::string(why);
    }
    if (best == 0 || best == static_cast<int>(score.size()) - 1)
        return std::string("the peak is at the edge of the lags searched");
    // Parabola through the peak and its neighbours: the vertex, and from the curvature a
    // resolution figure (used only when too few windows give a spread).
    const double ym = score[static_cast<std::size_t>(best - 1)], y0 = peak,
                 yp = score[static_cast<std::size_t>(best + 1)];
    const double denom = ym - 2.0 * y0 + yp;
    const double shift = denom < 0.0 ? 0.5 * (ym - yp) / denom : 0.0;
    const double lag_s = (best - max_lag + shift) * kGrid_s;
    const double curvature = -denom / (kGrid_s * kGrid_s);
    const double sigma =
        curvature > 0.0 ? std::sqrt(std::max(1e-12, 1.0 - peak) / curvature / n) : kGrid_s;
    return WindowLag{from + 0.5 * length, lag_s, sigma};
}
}  // namespace

std::optional<Vec3> rateAt(const RateSeries& s, double t) {
    if (s.t_s.size() < 2 || t < s.t_s.front() || t > s.t_s.back()) return std::nullopt;
    const auto it = std::upper_bound(s.t_s.begin(), s.t_s.end(), t);
    const std::size_t j =
        std::min<std::size_t>(static_cast<std::size_t>(it - s.t_s.begin()), s.t_s.size() - 1);
    const std::size_t i = j - 1;
    const double span = s.t_s[j] - s.t_s[i];
    const double a = span > 0.0 ? (t - s.t_s[i]) / span : 0.0;
    return (1.0 - a) * s.rate_radps[i] + a * s.rate_radps[j];
}

RateSeries ratesFromAttitudes(const std::vector<double>& t_s, const std::vector<Quat>& q) {
    RateSeries out;
    for (std::size_t k = 0; k + 1 < std::min(t_s.size(), q.size()); ++k) {
        const double dt = t_s[k + 1] - t_s[k];
        if (!(dt > 0.0)) continue;
        Quat next = q[k + 1];
        if (next.dot(q[k]) < 0.0) next.coeffs() *= -1.0;
        out.t_s.push_back(0.5 * (t_s[k] + t_s[k + 1]));
        out.rate_radps.push_back(2.0 * (q[k].conjugate() * next).vec() / dt);
    }
    return out;
}

RateSeries ratesFromGyro(const std::vector<double>& t_s, const std::vector<Vec3>& gyro) {
    const std::size_t n = std::min(t_s.size(), gyro.size());
    std::vector<double> dt;
    for (std::size_t k = 1; k < n; ++k) dt.push_back(t_s[k] - t_s[k - 1]);
    const double nominal = dt.empty() ? 0.0 : median(std::move(dt));
    RateSeries out;
    for (std::size_t k = 0; k < n; ++k) {
        const double interval = k == 0 ? nominal : t_s[k] - t_s[k - 1];
        const double taken = interval > 1.5 * nominal ? nominal : interval;
        out.t_s.push_back(t_s[k] - 0.5 * taken);
        out.rate_radps.push_back(gyro[k]);
    }
    return out;
}

std::variant<ClockAlignment, std::string> estimateClockAlignment(
    const RateSeries& board, const RateSeries& reference, const ClockAlignmentOptions& o,
    const std::optional<Quat>& reference_to_board) {
    if (board.t_s.size() < 2 || reference.t_s.size() < 2) return std::string("no data");
    // One grid step beyond the lags searched: from - lag lands on the series' first time only
    // to rounding, and a hair before it the reference "has no data" (a 20 s recording, whose
    // one window this was, was refused).
    const double search_s = (lagSteps(o) + 1) * kGrid_s;
    const double from = std::max(board.t_s.front(), reference.t_s.front()) + search_s;
    const double to = std::min(board.t_s.back(), reference.t_s.back()) - search_s;
    if (to - from < o.window_s) {
        char why[128];
        std::snprintf(why, sizeof why,
                      "the devices overlap for %.1f s: at least %.1f s are needed (a window and "
                      "the lags searched)",
                      std::max(0.0, to - from + 2 * search_s), o.window_s + 2 * search_s);
        return std::string(why);
    }
    const int windows = static_cast<int>((to - from) / o.window_s);
    std::vector<WindowLag> lags;
    std::string last_reason;
    for (int w = 0; w < windows; ++w) {
        auto lag =
            windowLag(board, reference, from + w * o.window_s, o.window_s, o, reference_to_board);
        if (auto* ok = std::get_if<WindowLag>(&lag))
            lags.push_back(*ok);
        else
            last_reason = std::get<std::string>(lag);
    }
    if (lags.empty())
        return "no window of " + std::to_string(windows) + " could be used: " + last_reason;
    ClockAlignment a;
    a.windows = static_cast<std::size_t>(windows);
    a.windows_used = lags.size();
    a.t0_s = lags.front().centre_s;
    if (lags.size() == 1) {
        a.offset_s = lags[0].lag_s;
        a.offset_sigma_s = lags[0].curvature_sigma_s;
        return a;
    }
    // lag = offset + drift (t - t0), ordinary least squares.
    const double n = static_cast<double>(lags.size());
    double st = 0, sl = 0, stt = 0, stl = 0;
    for (const WindowLag& l : lags) {
        const double t = l.centre_s - a.t0_s;
        st += t;
        sl += l.lag_s;
        stt += t * t;
        stl += t * l.lag_s;
    }
    const double det = n * stt - st * st;
    if (lags.size() == 2 || det <= 0.0) {
        a.offset_s = sl / n;
        a.drift = det > 0.0 ? (n * stl - st * sl) / det : 0.0;
        a.offset_sigma_s = std::max(lags[0].curvature_sigma_s, lags[1].curvature_sigma_s);
        a.drift_sigma = det > 0.0 ? a.offset_sigma_s * std::sqrt(n / det) : 0.0;
        return a;
    }
    a.drift = (n * stl - st * sl) / det;
    a.offset_s = (sl - a.drift * st) / n;
    double rss = 0.0;
    for (const WindowLag& l : lags) {
        const double r = l.lag_s - a.offset_s - a.drift * (l.centre_s - a.t0_s);
        rss += r * r;
    }
    const double s2 = rss / (n - 2.0);
    a.drift_sigma = std::sqrt(s2 * n / det);
    a.offset_sigma_s = std::sqrt(s2 * stt / det);
    return a;
}

}  // namespace imuwb::calib
