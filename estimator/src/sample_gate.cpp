// SPDX-License-Identifier: GPL-3.0-or-later
#include "imuwb/sample_gate.h"

#include <cmath>

namespace imuwb {

namespace {
bool atRange(const Vec3& v, double range) {
    return range > 0.0 && v.cwiseAbs().maxCoeff() >= 0.999 * range;
}
}  // namespace

GatedSample SampleGate::check(const ImuSample& s, RejectionCounts& counts) {
    GatedSample g;
    if (!std::isfinite(s.t_s) || !s.acc_mps2.allFinite() || !s.gyro_radps.allFinite() ||
        !s.mag_uT.allFinite()) {
        ++counts.non_finite;
        return g;
    }
    if (s.gyro_radps.cwiseAbs().maxCoeff() > config_.gyro_limit_radps ||
        s.acc_mps2.cwiseAbs().maxCoeff() > config_.acc_limit_mps2 ||
        s.mag_uT.cwiseAbs().maxCoeff() > config_.mag_limit_uT) {
        ++counts.implausible;
        return g;
    }
    if (have_previous_) {
        const double dt = s.t_s - previous_t_s_;
        if (!(dt > 0.0) || dt > config_.max_dt_s) {
            ++counts.bad_time_step;
            // A forward gap restarts the time base so that the stream recovers; a backward or
            // repeated stamp keeps the old one so that a single bad stamp costs one sample.
            if (dt > config_.max_dt_s) previous_t_s_ = s.t_s;
            return g;
        }
        g.dt_s = dt;
    } else {
        g.first = true;
    }
    have_previous_ = true;
    previous_t_s_ = s.t_s;
    g.accepted = true;

    g.gyro_saturated = atRange(s.gyro_radps, config_.gyro_range_radps);
    if (g.gyro_saturated) ++counts.saturated_gyro;

    const double min_norm2 = config_.min_vector_norm * config_.min_vector_norm;
    if (s.acc_mps2.squaredNorm() < min_norm2) {
        ++counts.zero_acc;
    } else if (atRange(s.acc_mps2, config_.acc_range_mps2)) {
        ++counts.saturated_acc;
        g.acc_saturated = true;
    } else {
        g.acc_usable = true;
    }
    if (s.mag_uT.squaredNorm() < min_norm2) {
        ++counts.zero_mag;
    } else {
        g.mag_usable = true;
    }
    return g;
}

}  // namespace imuwb
