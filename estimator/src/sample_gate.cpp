// SPDX-License-Identifier: GPL-3.0-or-later
#include "imuwb/sample_gate.h"

#include <cmath>

namespace imuwb {

namespace {
// A NaN or an infinite component makes the sum NaN or infinite, so a finite sum answers for all
// three at once; only a sum that overflowed (components near the largest double, which the
// plausibility limits refuse next) needs the component-wise test.
bool finite(const Vec3& v) { return std::isfinite(v.sum()) || v.allFinite(); }

bool atRange(double largest_magnitude, double range) {
    return range > 0.0 && largest_magnitude >= 0.999 * range;
}
}  // namespace

GatedSample SampleGate::check(const ImuSample& s, RejectionCounts& counts) {
    GatedSample g;
    if (!std::isfinite(s.t_s) || !finite(s.acc_mps2) || !finite(s.gyro_radps) ||
        !finite(s.mag_uT)) {
        ++counts.non_finite;
        return g;
    }
    // Each vector's largest magnitude answers plausibility and the range check alike.
    const double acc_max = s.acc_mps2.cwiseAbs().maxCoeff();
    const double gyro_max = s.gyro_radps.cwiseAbs().maxCoeff();
    const double mag_max = s.mag_uT.cwiseAbs().maxCoeff();
    if (gyro_max > config_.gyro_limit_radps || acc_max > config_.acc_limit_mps2 ||
        mag_max > config_.mag_limit_uT) {
        ++counts.implausible;
        return g;
    }
    if (have_previous_) {
        const double dt = s.t_s - previous_t_s_;
        if (!(dt > 0.0) || dt > config_.max_dt_s) {
            ++counts.bad_time_step;
            // A forward gap restarts the time base so that the stream recovers; a backward or
            // repeated stamp keeps the old one so that a single bad stamp costs one sample.
            if (dt > config_.max_dt_s) {
                previous_t_s_ = s.t_s;
                gap_pending_ = true;
            }
            return g;
        }
        g.dt_s = dt;
        g.after_gap = gap_pending_;
        gap_pending_ = false;
    } else {
        g.first = true;
    }
    have_previous_ = true;
    previous_t_s_ = s.t_s;
    g.accepted = true;

    g.gyro_saturated = atRange(gyro_max, config_.gyro_range_radps);
    if (g.gyro_saturated) ++counts.saturated_gyro;

    const double min_norm2 = config_.min_vector_norm * config_.min_vector_norm;
    if (s.acc_mps2.squaredNorm() < min_norm2) {
        ++counts.zero_acc;
    } else if (atRange(acc_max, config_.acc_range_mps2)) {
        ++counts.saturated_acc;
        g.acc_saturated = true;
    } else {
        g.acc_usable = true;
    }
    turn_since_mag_change_rad_ += s.gyro_radps * g.dt_s;
    const double held_turn = config_.held_mag_turn_rad;
    if (s.mag_uT.squaredNorm() < min_norm2) {
        ++counts.zero_mag;
    } else if (s.mag_uT == last_mag_uT_ && held_turn > 0.0 &&
               turn_since_mag_change_rad_.cross(s.mag_uT).squaredNorm() >
                   held_turn * held_turn * s.mag_uT.squaredNorm()) {
        ++counts.held_mag;
    } else {
        g.mag_usable = true;
        if (s.mag_uT != last_mag_uT_) turn_since_mag_change_rad_.setZero();
        last_mag_uT_ = s.mag_uT;
    }
    return g;
}

}  // namespace imuwb
