// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// The one place that states the workbench's frame and quaternion conventions.
// Every other file refers here instead of restating them.
//
// Earth frame: NED, as in Ye, Du, Wang (2012): X towards magnetic north, Y east, Z down.
// Body frame:  X forward, Y right, Z down (FRD). Imported data keeps its own sensor axes;
//              the filters only need a right-handed body frame.
// Quaternion:  Hamilton convention (i*j = k), stored [w, x, y, z], unit norm, rotating
//              body to earth: v_earth = q * v_body * conj(q). Eigen::Quaterniond follows the
//              Hamilton convention, so `q * v` and `q.toRotationMatrix() * v` map body to earth.
// Euler:       aerospace Z-Y-X sequence, R_body_to_earth = Rz(yaw) * Ry(pitch) * Rx(roll);
//              roll in [-pi, pi], pitch in [-pi/2, pi/2], yaw in [-pi, pi], all in radians.
// Accelerometer: specific force f = a - g in the body frame [m/s^2]. At rest a = 0, so a level
//              board reads f = -g_body = (0, 0, -9.81): "up" is the direction the
//              accelerometer reads positive.
// Gyroscope:   angular rate of the body relative to the earth, in body axes [rad/s]; a sample
//              is the mean rate over the interval that ends at its time stamp (the filters
//              hold it over that interval; the simulator makes it so).
// Magnetometer: field in body axes [uT]; the earth field in NED is m_r = (m_n, 0, m_d),
//              m_d > 0 in the northern hemisphere.

#include <numbers>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace imuwb {

using Quat = Eigen::Quaterniond;
using Vec3 = Eigen::Vector3d;

// Standard gravity [m/s^2] (CGPM 1901), the default magnitude of g.
inline constexpr double kStandardGravity_mps2 = 9.80665;
inline constexpr double kRadPerDeg = std::numbers::pi / 180.0;

// Gravity as an acceleration in NED [m/s^2].
inline Vec3 gravityNed_mps2(double g_mps2 = kStandardGravity_mps2) { return {0.0, 0.0, g_mps2}; }

// What an ideal accelerometer at rest reads in the body frame [m/s^2].
inline Vec3 specificForceAtRest_mps2(const Quat& body_to_ned,
                                     double g_mps2 = kStandardGravity_mps2) {
    return -(body_to_ned.conjugate() * gravityNed_mps2(g_mps2));
}

struct EulerZyx {
    double roll_rad = 0.0;
    double pitch_rad = 0.0;
    double yaw_rad = 0.0;
};

EulerZyx eulerFromQuat(const Quat& body_to_earth);
Quat quatFromEuler(const EulerZyx& euler);

// ENU <-> NED earth-frame change (x_ned = y_enu, y_ned = x_enu, z_ned = -z_enu): a rotation of
// 180 deg about (1, 1, 0)/sqrt(2); it is its own inverse. Applies to the earth side of a
// body-to-earth quaternion only; the body axes stay what they are.
Quat enuToNed(const Quat& body_to_enu);
Quat nedToEnu(const Quat& body_to_ned);
Vec3 enuToNed(const Vec3& v_enu);

// A quaternion with every component NaN marks "no attitude for this sample".
Quat missingAttitude();
bool isMissing(const Quat& q);

// Attitude from a specific-force and a magnetic-field measurement in the body frame, by
// TRIAD: down = -f/|f|, east = down x m, north = east x down. Returns body-to-NED with
// X towards magnetic north. Requires non-parallel, non-zero inputs (checked by the caller).
Quat attitudeFromAccMag(const Vec3& acc_mps2, const Vec3& mag_uT);
// Tilt only (yaw = 0) from a specific-force measurement.
Quat attitudeFromAcc(const Vec3& acc_mps2);

}  // namespace imuwb
