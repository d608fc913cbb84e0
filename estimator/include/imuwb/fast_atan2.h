// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// atan2 without the library call, for the heading innovation computed on every magnetometer
// reading (a tenth of a step's cost with glibc's atan2). atan(z) = z p(z^2) on [0, 1], p of
// degree 8 fitted to the minimax error (Lawson's iteration on 4000 Chebyshev nodes), then the
// octant: |error| < 6e-9 rad over all (y, x) (test_ekf_model checks it against std::atan2).

#include <cmath>
#include <numbers>

namespace imuwb {

inline double fastAtan2(double y, double x) {
    const double ax = std::abs(x), ay = std::abs(y);
    const double big = ax > ay ? ax : ay;
    if (!(big > 0.0)) return 0.0;
    const double z = (ax > ay ? ay : ax) / big;
    const double t = z * z;
    double a =
        z *
        (0.9999998863824124 +
         t * (-0.3333259702551707 +
              t * (0.19985906730920228 +
                   t * (-0.14161228974377232 +
                        t * (0.10498945346340412 +
                             t * (-0.07234855979153985 +
                                  t * (0.0397812084945645 + t * (-0.014401349226393398 +
                                                                 t * 0.0024567225209325555))))))));
    if (ay > ax) a = 0.5 * std::numbers::pi - a;
    if (x < 0.0) a = std::numbers::pi - a;
    return y < 0.0 ? -a : a;
}

}  // namespace imuwb
