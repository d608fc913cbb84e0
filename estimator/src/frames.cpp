// SPDX-License-Identifier: GPL-3.0-or-later
#include "imuwb/frames.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace imuwb {

EulerZyx eulerFromQuat(const Quat& q) {
    const double w = q.w(), x = q.x(), y = q.y(), z = q.z();
    EulerZyx e;
    e.roll_rad = std::atan2(2.0 * (w * x + y * z), 1.0 - 2.0 * (x * x + y * y));
    const double sin_pitch = std::clamp(2.0 * (w * y - z * x), -1.0, 1.0);
    e.pitch_rad = std::asin(sin_pitch);
    e.yaw_rad = std::atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z));
    return e;
}

Quat quatFromEuler(const EulerZyx& e) {
    return Quat(Eigen::AngleAxisd(e.yaw_rad, Vec3::UnitZ()) *
                Eigen::AngleAxisd(e.pitch_rad, Vec3::UnitY()) *
                Eigen::AngleAxisd(e.roll_rad, Vec3::UnitX()));
}

namespace {
const Quat& enuNedSwap() {
    static const Quat q(0.0, std::sqrt(0.5), std::sqrt(0.5), 0.0);
    return q;
}
}  // namespace

Quat enuToNed(const Quat& body_to_enu) { return (enuNedSwap() * body_to_enu).normalized(); }
Quat nedToEnu(const Quat& body_to_ned) { return (enuNedSwap() * body_to_ned).normalized(); }
Vec3 enuToNed(const Vec3& v) { return {v.y(), v.x(), -v.z()}; }

Quat missingAttitude() {
    const double n = std::numeric_limits<double>::quiet_NaN();
    return Quat(n, n, n, n);
}

bool isMissing(const Quat& q) { return !q.coeffs().allFinite(); }

Quat attitudeFromAccMag(const Vec3& acc_mps2, const Vec3& mag_uT) {
    const Vec3 down = -acc_mps2.normalized();
    const Vec3 east = down.cross(mag_uT).normalized();
    const Vec3 north = east.cross(down);
    // Rows of the body-to-earth matrix are the earth axes expressed in the body frame.
    Eigen::Matrix3d body_to_ned;
    body_to_ned.row(0) = north.transpose();
    body_to_ned.row(1) = east.transpose();
    body_to_ned.row(2) = down.transpose();
    return Quat(body_to_ned).normalized();
}

Quat attitudeFromAcc(const Vec3& f) {
    EulerZyx e;
    e.roll_rad = std::atan2(-f.y(), -f.z());
    e.pitch_rad = std::atan2(f.x(), std::hypot(f.y(), f.z()));
    return quatFromEuler(e);
}

}  // namespace imuwb
