// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Time alignment of a reference attitude that comes from another clock (a second board, an
// imported file, an optical system's truth: BROAD's IMU lags its own by 2.5 ms,
// docs/estimator.md): the offset that best lines up the gyro's rate magnitude |w| with the rate the
// reference implies, |w_ref(t)| = |2 log(q(t)^-1 q(t + dt))| / dt, by normalised
// cross-correlation over lags within +-max_offset, refined to a fraction of a sample by a
// parabola through the peak. A positive offset means the reference lags the IMU: its attitude
// at session time t belongs to t - offset.

#include "imuwb/imu_sample.h"

namespace imuwb {

struct ReferenceOffset {
    double offset_s = 0.0;
    double correlation = 0.0;  // normalised, at the peak (1 = identical shapes)
    std::size_t samples = 0;   // used
};

// `attitudes`: one per sample of `session` (its reference or its truth). Throws
// std::invalid_argument when it has no attitude per sample, or too little motion.
ReferenceOffset estimateReferenceOffset(const Session& session, const std::vector<Quat>& attitudes,
                                        double max_offset_s = 2.0);

// `attitudes` (one per sample of `session`) resampled at t - offset (slerp; missing outside
// its span). Throws std::invalid_argument, leaving them as they were, when they are not one
// per sample.
void shiftReference(const Session& session, std::vector<Quat>& attitudes, double offset_s);

}  // namespace imuwb
