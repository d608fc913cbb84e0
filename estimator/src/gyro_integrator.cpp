// SPDX-License-Identifier: GPL-3.0-or-later
#include "imuwb/gyro_integrator.h"

#include "imuwb/ekf_model.h"

namespace imuwb {

void GyroIntegrator::reset() {
    gate_.reset();
    rejections_ = {};
    initialised_ = false;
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
        initialised_ = true;
        return true;
    }
    // The same exact zero-order-hold increment as the EKF (ekf_model.h).
    const ekf::Quat4 dq = ekf::rotationIncrement(s.gyro_radps * g.dt_s);
    q_ = (q_ * ekf::fromVector(dq)).normalized();
    return true;
}

}  // namespace imuwb
