// SPDX-License-Identifier: GPL-3.0-or-later
#include "imuwb/attitude_resampling.h"

#include <algorithm>

namespace imuwb {

std::vector<Quat> resampleAttitudes(const std::vector<double>& times,
                                    const std::vector<Quat>& attitudes,
                                    const std::vector<double>& at) {
    std::vector<Quat> out;
    out.reserve(at.size());
    for (const double t : at) {
        if (times.empty() || t < times.front() || t > times.back()) {
            out.push_back(missingAttitude());
            continue;
        }
        // The last attitude at or before t, and the next one.
        const auto j = static_cast<std::size_t>(std::upper_bound(times.begin(), times.end(), t) -
                                                times.begin() - 1);
        const std::size_t k = std::min(j + 1, times.size() - 1);
        if (isMissing(attitudes[j]) || isMissing(attitudes[k])) {
            out.push_back(missingAttitude());
            continue;
        }
        const double span = times[k] - times[j];
        const double x = span > 0.0 ? (t - times[j]) / span : 0.0;
        out.push_back(attitudes[j].normalized().slerp(x, attitudes[k].normalized()));
    }
    return out;
}

}  // namespace imuwb
