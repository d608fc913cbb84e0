// SPDX-License-Identifier: GPL-3.0-or-later
#include "imuwb/calib/allan_deviation.h"

#include <cmath>

namespace imuwb::calib {

std::vector<AllanPoint> overlappingAllanDeviation(const std::vector<double>& values, double tau0) {
    std::vector<AllanPoint> out;
    const std::size_t n = values.size();
    if (n < 8 || !(tau0 > 0.0)) return out;
    // Integrated angle in long double: 7 M samples of a ~0.01 rad/s signal would lose the
    // differences of a double sum.
    std::vector<long double> theta(n + 1, 0.0L);
    for (std::size_t i = 0; i < n; ++i)
        theta[i + 1] = theta[i] + static_cast<long double>(values[i]) * tau0;
    for (std::size_t m = 1; 2 * m <= n / 2; m *= 2) {
        const std::size_t terms = n + 1 - 2 * m;
        long double sum = 0.0L;
        for (std::size_t k = 0; k < terms; ++k) {
            const long double d = theta[k + 2 * m] - 2.0L * theta[k + m] + theta[k];
            sum += d * d;
        }
        const double tau = static_cast<double>(m) * tau0;
        const double avar =
            static_cast<double>(sum / (2.0L * tau * tau * static_cast<long double>(terms)));
        out.push_back({tau, std::sqrt(avar), terms});
    }
    return out;
}

}  // namespace imuwb::calib
