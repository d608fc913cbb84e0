// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Process and measurement models of the attitude EKF of Ye, Du, Wang (2012), as pure functions
// with their analytic Jacobians (tests compare them with numeric ones). Frames: see frames.h.
//
// State x = [q_w, q_x, q_y, q_z, b_x, b_y, b_z]: body-to-NED quaternion and gyro bias [rad/s].
//
// Process, continuous (paper eq. for the kinematics and the Gauss-Markov bias):
//   dq/dt = 1/2 q (x) [0, omega_m - b],   db/dt = -beta (.) b + w
// Discretised exactly for a rate held constant over the step (zero-order hold on omega_m):
//   q_{k+1} = q_k (x) dq(theta),  theta = (omega_m - b_k) dt,
//   dq(theta) = [cos(|theta|/2), sin(|theta|/2) theta/|theta|]
//   b_{k+1} = exp(-beta dt) (.) b_k
// so F = [[M_R(dq), M_L(q) d(dq)/d(theta) (-dt)], [0, diag(exp(-beta dt))]], with M_R, M_L the
// right / left quaternion-product matrices and d(dq)/d(theta) differentiated exactly.
//
// Measurement of an earth-frame vector v_e in the body frame: h(q) = C(q)^T v_e, with C(q) the
// homogeneous (unnormalised) rotation matrix, quadratic in q, so H = dh/dq is linear in q and
// has no bias columns. The accelerometer uses v_e = -g (specific force, frames.h), the
// magnetometer v_e = m_r.

#include <Eigen/Core>
#include <cmath>

#include "imuwb/frames.h"

namespace imuwb::ekf {

using State = Eigen::Matrix<double, 7, 1>;
using Matrix7 = Eigen::Matrix<double, 7, 7>;
using Matrix34 = Eigen::Matrix<double, 3, 4>;
using Matrix43 = Eigen::Matrix<double, 4, 3>;
using Quat4 = Eigen::Vector4d;  // [w, x, y, z]

inline Quat4 toVector(const Quat& q) { return {q.w(), q.x(), q.y(), q.z()}; }
inline Quat fromVector(const Quat4& v) { return Quat(v(0), v(1), v(2), v(3)); }

// q (x) p = rightProductMatrix(p) q = leftProductMatrix(q) p. Inline: the filter builds them on
// every sample, and a call returns the matrix through memory.
inline Eigen::Matrix4d rightProductMatrix(const Quat4& p) {
    const double w = p(0), x = p(1), y = p(2), z = p(3);
    Eigen::Matrix4d m;
    m << w, -x, -y, -z,  //
        x, w, z, -y,     //
        y, -z, w, x,     //
        z, y, -x, w;
    return m;
}

inline Eigen::Matrix4d leftProductMatrix(const Quat4& q) {
    const double w = q(0), x = q(1), y = q(2), z = q(3);
    Eigen::Matrix4d m;
    m << w, -x, -y, -z,  //
        x, w, -z, y,     //
        y, z, w, -x,     //
        z, -y, x, w;
    return m;
}

// The tangent basis of q: q (x) [0, v] = tangentBasis(q) v (the last three columns of
// leftProductMatrix(q)). For unit q its columns are orthonormal and orthogonal to q, and a small
// rotation delta_theta of the body frame moves q by 1/2 tangentBasis(q) delta_theta, to first
// order. Its transpose takes a quaternion w to the vector part of q* (x) w.
inline Matrix43 tangentBasis(const Quat4& q) {
    const double w = q(0), x = q(1), y = q(2), z = q(3);
    Matrix43 m;
    m << -x, -y, -z,  //
        w, -z, y,     //
        z, w, -x,     //
        -y, x, w;
    return m;
}

// dq(theta) above and its exact 4x3 derivative.
Quat4 rotationIncrement(const Vec3& theta_rad);
Matrix43 rotationIncrementJacobian(const Vec3& theta_rad);
// Below this rotation per step (5.7 deg; 10 rad/s at 100 Hz) the power series in
// y = |theta|^2 / 4 below are exact to double precision (first omitted term < 1e-19), and they
// need no square root, division or sine.
inline constexpr double kSeriesAngle2 = 0.01;

// Both at once (one sine and cosine). Inline: the prediction takes one on every sample.
inline void rotationIncrementWithJacobian(const Vec3& theta, Quat4& dq, Matrix43& j) {
    const double phi2 = theta.squaredNorm();
    double c, s_over_phi, g;
    if (phi2 < kSeriesAngle2) {
        const double y = 0.25 * phi2;
        // c = cos(phi/2) = sum (-y)^n / (2n)!, s/phi = sin(phi/2)/phi = 1/2 sum (-y)^n / (2n+1)!,
        // g = (c/2 - s/phi) / phi^2 = 1/8 sum_{n>=1} (-1)^n y^(n-1) 2n / (2n+1)!.
        c = 1.0 + y * (-1.0 / 2 + y * (1.0 / 24 + y * (-1.0 / 720 +
                                                       y * (1.0 / 40320 + y * (-1.0 / 3628800)))));
        s_over_phi =
            0.5 * (1.0 + y * (-1.0 / 6 +
                              y * (1.0 / 120 + y * (-1.0 / 5040 +
                                                    y * (1.0 / 362880 + y * (-1.0 / 39916800))))));
        g = 0.125 * (-1.0 / 3 +
                     y * (1.0 / 30 + y * (-1.0 / 840 + y * (1.0 / 45360 + y * (-1.0 / 3991680)))));
    } else {
        const double phi = std::sqrt(phi2);
        const double s = std::sin(0.5 * phi);
        c = std::cos(0.5 * phi);
        s_over_phi = s / phi;
        g = (0.5 * c - s_over_phi) / phi2;
    }
    dq << c, s_over_phi * theta;
    // d(dq)/d(theta): the scalar part -1/2 (s/phi) theta^T, the vector part
    // (s/phi) I + (c/2 - s/phi) theta theta^T / phi^2.
    j.row(0) = -0.5 * s_over_phi * theta.transpose();
    j.bottomRows<3>() = s_over_phi * Eigen::Matrix3d::Identity() + g * (theta * theta.transpose());
}

// x_{k+1} = f(x_k, omega_m, dt) and F = df/dx at x_k.
State propagateState(const State& x, const Vec3& gyro_radps, double dt_s, const Vec3& beta_per_s);
Matrix7 processJacobian(const State& x, const Vec3& gyro_radps, double dt_s,
                        const Vec3& beta_per_s);

// h(q) = C(q)^T v_earth and H = dh/dq (3x4).
Vec3 bodyVector(const Quat4& q, const Vec3& v_earth);
// Inline, as the product matrices above: every vector update takes one.
inline Matrix34 bodyVectorJacobian(const Quat4& q, const Vec3& v) {
    const double w = q(0), x = q(1), y = q(2), z = q(3);
    const double vx = v.x(), vy = v.y(), vz = v.z();
    // Each entry is d/dq of bodyVector(); the three rows share four distinct linear forms.
    const double a = w * vx + z * vy - y * vz;
    const double b = x * vx + y * vy + z * vz;
    const double c = -y * vx + x * vy - w * vz;
    const double d = -z * vx + w * vy + x * vz;
    Matrix34 h;
    h << a, b, c, d,   //
        d, -c, b, -a,  //
        -c, -d, a, b;
    return 2.0 * h;
}

// Heading of a body-frame field after rotating it to the earth frame with q:
// psi(q) = atan2(e_y, e_x), e = C(q) m_body, and dpsi/dq (1x4). Used by the robust filter's
// heading-only magnetometer update; psi is the yaw error of q when the field's reference
// points along +X.
double fieldHeading(const Quat4& q, const Vec3& m_body);
Eigen::RowVector4d fieldHeadingJacobian(const Quat4& q, const Vec3& m_body);
// The same with e = C(q) m_body already known.
Eigen::RowVector4d fieldHeadingJacobian(const Quat4& q, const Vec3& m_body, const Vec3& e);

}  // namespace imuwb::ekf
