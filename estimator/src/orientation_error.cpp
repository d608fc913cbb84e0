// SPDX-License-Identifier: GPL-3.0-or-later
#include "imuwb/orientation_error.h"

#include <algorithm>
#include <cmath>

namespace imuwb {

OrientationError orientationError(const Quat& estimate, const Quat& truth) {
    const Quat e = (estimate.normalized() * truth.normalized().conjugate()).normalized();
    const double w = std::abs(e.w());
    OrientationError err;
    err.total_rad = 2.0 * std::acos(std::min(1.0, w));
    err.heading_rad = 2.0 * std::atan(std::abs(e.z()) / std::max(w, 1e-300));
    err.inclination_rad = 2.0 * std::acos(std::min(1.0, std::sqrt(e.w() * e.w() + e.z() * e.z())));
    return err;
}

double rootMeanSquare(const std::vector<double>& values) {
    if (values.empty()) return 0.0;
    double sum = 0.0;
    for (double v : values) sum += v * v;
    return std::sqrt(sum / static_cast<double>(values.size()));
}

double percentile(std::vector<double> values, double fraction) {
    if (values.empty()) return 0.0;
    std::sort(values.begin(), values.end());
    const double pos = std::clamp(fraction, 0.0, 1.0) * static_cast<double>(values.size() - 1);
    const auto lo = static_cast<std::size_t>(std::floor(pos));
    const std::size_t hi = std::min(lo + 1, values.size() - 1);
    return values[lo] + (pos - static_cast<double>(lo)) * (values[hi] - values[lo]);
}

}  // namespace imuwb
