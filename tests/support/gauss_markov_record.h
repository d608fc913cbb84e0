// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// One gyro axis at rest: a first-order Gauss-Markov bias plus white noise, sampled exactly
// (b_{k+1} = e^{-beta dt} b_k + w, var w = sigma^2 (1 - e^{-2 beta dt})), the bias started from
// its stationary distribution. `white` is the per-sample standard deviation; `path`, when given,
// gets the bias itself at every sample (what an oracle would see).

#include <cmath>
#include <random>
#include <vector>

namespace imuwb::test_support {

inline std::vector<double> gaussMarkovRecord(double beta, double sigma, double white, double dt,
                                             double seconds, unsigned seed,
                                             std::vector<double>* path = nullptr) {
    std::mt19937_64 rng(seed);
    std::normal_distribution<double> n(0.0, 1.0);
    const double phi = std::exp(-beta * dt), step = sigma * std::sqrt(1.0 - phi * phi);
    std::vector<double> x(static_cast<std::size_t>(seconds / dt));
    if (path) path->resize(x.size());
    double b = sigma * n(rng);
    for (std::size_t i = 0; i < x.size(); ++i) {
        if (path) (*path)[i] = b;
        x[i] = b + white * n(rng);
        b = phi * b + step * n(rng);
    }
    return x;
}

}  // namespace imuwb::test_support
