// SPDX-License-Identifier: GPL-3.0-or-later
#include "imuwb/reference_alignment.h"

#include "imuwb/attitude_resampling.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace imuwb {

namespace {

double rotationAngle(const Quat& a, const Quat& b) { return a.angularDistance(b); }

}  // namespace

ReferenceOffset estimateReferenceOffset(const Session& s, const std::vector<Quat>& attitudes,
                                        double max_offset_s) {
    const std::size_t n = s.samples.size();
    if (attitudes.size() != n || n < 100)
        throw std::invalid_argument("the session has no attitude per sample to align");
    const double dt = (s.samples.back().t_s - s.samples.front().t_s) / static_cast<double>(n - 1);
    if (!(dt > 0.0)) throw std::invalid_argument("the session's time does not advance");
    // Both rate magnitudes on the session's (nearly uniform) sample grid; NaN where unknown.
    std::vector<double> gyro(n), ref(n, NAN);
    for (std::size_t i = 0; i < n; ++i) gyro[i] = s.samples[i].gyro_radps.norm();
    // The backward difference: a gyro sample is the mean rate over the interval that ends at it
    // (imu_sample.h).
    for (std::size_t i = 1; i < n; ++i) {
        if (isMissing(attitudes[i - 1]) || isMissing(attitudes[i])) continue;
        const double h = s.samples[i].t_s - s.samples[i - 1].t_s;
        if (h > 0.0) ref[i] = rotationAngle(attitudes[i - 1], attitudes[i]) / h;
    }
    const auto max_lag = static_cast<long>(std::ceil(max_offset_s / dt));
    std::vector<double> score(static_cast<std::size_t>(2 * max_lag + 1), -2.0);
    std::size_t used = 0;
    for (long lag = -max_lag; lag <= max_lag; ++lag) {
        // Reference lagging by `lag` samples: ref[i + lag] belongs with gyro[i].
        double sg = 0, sr = 0, sgg = 0, srr = 0, sgr = 0;
        std::size_t m = 0;
        for (long i = std::max(0L, -lag);
             i < static_cast<long>(n) && i + lag < static_cast<long>(n); ++i) {
            const double r = ref[static_cast<std::size_t>(i + lag)];
            if (std::isnan(r)) continue;
            const double g = gyro[static_cast<std::size_t>(i)];
            sg += g;
            sr += r;
            sgg += g * g;
            srr += r * r;
            sgr += g * r;
            ++m;
        }
        if (m < 50) continue;
        const double mm = static_cast<double>(m);
        const double cov = sgr / mm - sg * sr / (mm * mm);
        const double vg = sgg / mm - sg * sg / (mm * mm), vr = srr / mm - sr * sr / (mm * mm);
        if (vg <= 0.0 || vr <= 0.0) continue;
        score[static_cast<std::size_t>(lag + max_lag)] = cov / std::sqrt(vg * vr);
        used = std::max(used, m);
    }
    const auto best = std::max_element(score.begin(), score.end());
    if (*best <= 0.3)
        throw std::invalid_argument("too little motion to align the reference (best correlation " +
                                    std::to_string(*best).substr(0, 4) + "): record some turns");
    const auto k = best - score.begin();
    double fraction = 0.0;
    if (k > 0 && k + 1 < static_cast<long>(score.size()) &&
        score[static_cast<std::size_t>(k - 1)] > -2.0 &&
        score[static_cast<std::size_t>(k + 1)] > -2.0) {
        const double a = score[static_cast<std::size_t>(k - 1)], b = *best,
                     c = score[static_cast<std::size_t>(k + 1)];
        const double denom = a - 2.0 * b + c;
        if (denom < 0.0) fraction = 0.5 * (a - c) / denom;
    }
    ReferenceOffset out;
    out.offset_s = (static_cast<double>(k - max_lag) + fraction) * dt;
    out.correlation = *best;
    out.samples = used;
    return out;
}

void shiftReference(const Session& s, std::vector<Quat>& attitudes, double offset_s) {
    if (attitudes.size() != s.samples.size())
        throw std::invalid_argument("the session has no attitude per sample to shift (" +
                                    std::to_string(attitudes.size()) + " attitudes for " +
                                    std::to_string(s.samples.size()) + " samples)");
    // The reference's attitude at session time t is the one it logged at t + offset.
    std::vector<double> times, at;
    times.reserve(s.samples.size());
    at.reserve(s.samples.size());
    for (const ImuSample& smp : s.samples) {
        times.push_back(smp.t_s);
        at.push_back(smp.t_s + offset_s);
    }
    attitudes = resampleAttitudes(times, attitudes, at);
}

}  // namespace imuwb
