// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Overlapping Allan deviation of a rate signal (IEEE Std 952-1997, annex C):
//   theta_k = cumulative sum of the rate times tau0 (the integrated angle),
//   AVAR(m tau0) = sum_k (theta_{k+2m} - 2 theta_{k+m} + theta_k)^2 / (2 (m tau0)^2 (N - 2m)),
// for octave-spaced m = 1, 2, 4, ... up to N / 4; O(N) per tau.

#include <vector>

namespace imuwb::calib {

struct AllanPoint {
    double tau_s = 0.0;
    double adev = 0.0;         // in the unit of the signal
    std::size_t clusters = 0;  // N - 2m terms in the sum
};

// `values` sampled every `tau0_s`; an empty result for fewer than 8 values.
std::vector<AllanPoint> overlappingAllanDeviation(const std::vector<double>& values, double tau0_s);

}  // namespace imuwb::calib
