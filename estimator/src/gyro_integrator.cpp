// SPDX-License-Identifier: GPL-3.0-or-later
#include "imuwb/gyro_integrator.h"

#include <cmath>

#include "imuwb/ekf_model.h"

namespace imuwb {

void GyroIntegrator::reset() {
    gate_.reset();
    rejections_ = {};
    initialised_ = false;
    heading_set_ = false;
    time_s_ = 0.0;
    q_ = Quat::Identity();
}

bool GyroIntegrator::update(const ImuSample& s) {
    const GatedSample g = gate_.check(s, rejections_);
    if (!g.accepted) return false;
    if (!initialised_) {
        if (!g.acc_usable) return true;
        const bool heading =
            g.mag_usable && s.acc_mps2.normalized().cross(s.mag_uT.normalized()).norm() > 0.1;
        q_ = heading ? attitudeFromAccMag(s.acc_mps2, s.mag_uT) : attitudeFromAcc(s.acc_mps2);
        heading_set_ = g.mag_usable;
        initialised_ = true;
        return true;
    }
    // The same exact zero-order-hold increment as the EKF (ekf_model.h).
    const ekf::Quat4 dq = ekf::rotationIncrement(s.gyro_radps * g.dt_s);
    q_ = (q_ * ekf::fromVector(dq)).normalized();
    time_s_ += g.dt_s;
    if (g.mag_usable && !heading_set_) {
        // The first field reading after the start: turn about the vertical so that its
        // horizontal part points north, as TRIAD would have.
        const Vec3 e = q_ * s.mag_uT;
        q_ = (Quat(Eigen::AngleAxisd(-std::atan2(e.y(), e.x()), Vec3::UnitZ())) * q_).normalized();
        heading_set_ = true;
    }
    return true;
}

}  // namespace imuwb
