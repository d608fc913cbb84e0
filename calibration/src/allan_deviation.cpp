// SPDX-License-Identifier: GPL-3.0-or-later
#include "imuwb/calib/allan_deviation.h"

#include <cmath>

namespace imuwb::calib {

std::vector<AllanPoint> overlappingAllanDeviation(const std::vector<double>& values, double tau0) {
    std::vector<AllanPoint> out;
    const std::size_t n = values.size();
    if (n < 8 || !(tau0 > 0.0)) return out;
    // AVAR does not see a constant rate, so the mean (summed in long double) is removed first:
    // the integrated angle then stays a small random walk and a double keeps its differences to
    // ~1e-11 relative even at 7 M samples, at a fraction of long double's cost.
    long double total = 0.0L;
    for (const double v : values) total += v;
    const double mean = static_cast<double>(total / static_cast<long double>(n));
    std::vector<double> theta(n + 1, 0.0);
    for (std::size_t i = 0; i < n; ++i) theta[i + 1] = theta[i] + (values[i] - mean) * tau0;
    for (std::size_t m = 1; 2 * m <= n / 2; m *= 2) {
        const std::size_t terms = n + 1 - 2 * m;
        // Four partial sums: independent chains the compiler can keep in vector registers.
        double sum[4] = {0.0, 0.0, 0.0, 0.0};
        std::size_t k = 0;
        for (; k + 4 <= terms; k += 4)
            for (std::size_t j = 0; j < 4; ++j) {
                const double d = theta[k + j + 2 * m] - 2.0 * theta[k + j + m] + theta[k + j];
                sum[j] += d * d;
            }
        for (; k < terms; ++k) {
            const double d = theta[k + 2 * m] - 2.0 * theta[k + m] + theta[k];
            sum[0] += d * d;
        }
        const double tau = static_cast<double>(m) * tau0;
        const double avar =
            (sum[0] + sum[1] + sum[2] + sum[3]) / (2.0 * tau * tau * static_cast<double>(terms));
        out.push_back({tau, std::sqrt(avar), terms});
    }
    return out;
}

}  // namespace imuwb::calib
