// SPDX-License-Identifier: GPL-3.0-or-later
#include "imuwb/ekf_model.h"

#include <cmath>

namespace imuwb::ekf {

namespace {
// Below this rotation per step (5.7 deg; 10 rad/s at 100 Hz) the power series in
// y = |theta|^2 / 4 below are exact to double precision (first omitted term < 1e-19), and they
// need no square root, division or sine.
constexpr double kSeriesAngle2 = 0.01;
}  // namespace

void rotationIncrementWithJacobian(const Vec3& theta, Quat4& dq, Matrix43& j) {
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

Quat4 rotationIncrement(const Vec3& theta) {
    Quat4 dq;
    Matrix43 j;
    rotationIncrementWithJacobian(theta, dq, j);
    return dq;
}

Matrix43 rotationIncrementJacobian(const Vec3& theta) {
    Quat4 dq;
    Matrix43 j;
    rotationIncrementWithJacobian(theta, dq, j);
    return j;
}

State propagateState(const State& x, const Vec3& gyro, double dt, const Vec3& beta) {
    const Vec3 theta = (gyro - x.tail<3>()) * dt;
    State next;
    next.head<4>() = rightProductMatrix(rotationIncrement(theta)) * x.head<4>();
    next.tail<3>() = (-beta * dt).array().exp().matrix().cwiseProduct(x.tail<3>());
    return next;
}

Matrix7 processJacobian(const State& x, const Vec3& gyro, double dt, const Vec3& beta) {
    const Vec3 theta = (gyro - x.tail<3>()) * dt;
    Matrix7 f = Matrix7::Zero();
    f.topLeftCorner<4, 4>() = rightProductMatrix(rotationIncrement(theta));
    f.topRightCorner<4, 3>() =
        -dt * leftProductMatrix(x.head<4>()) * rotationIncrementJacobian(theta);
    f.bottomRightCorner<3, 3>().diagonal() = (-beta * dt).array().exp().matrix();
    return f;
}

Vec3 bodyVector(const Quat4& q, const Vec3& v) {
    const double w = q(0), x = q(1), y = q(2), z = q(3);
    const double vx = v.x(), vy = v.y(), vz = v.z();
    return {
        (w * w + x * x - y * y - z * z) * vx + 2 * (x * y + w * z) * vy + 2 * (x * z - w * y) * vz,
        2 * (x * y - w * z) * vx + (w * w - x * x + y * y - z * z) * vy + 2 * (y * z + w * x) * vz,
        2 * (x * z + w * y) * vx + 2 * (y * z - w * x) * vy + (w * w - x * x - y * y + z * z) * vz};
}

namespace {
// e = C(q) m_body, the homogeneous rotation applied forwards (body to earth).
Vec3 earthVector(const Quat4& q, const Vec3& m) {
    const Quat4 conj(q(0), -q(1), -q(2), -q(3));
    return bodyVector(conj, m);
}
}  // namespace

double fieldHeading(const Quat4& q, const Vec3& m_body) {
    const Vec3 e = earthVector(q, m_body);
    return std::atan2(e.y(), e.x());
}

Eigen::RowVector4d fieldHeadingJacobian(const Quat4& q, const Vec3& m_body) {
    const Quat4 conj(q(0), -q(1), -q(2), -q(3));
    return fieldHeadingJacobian(q, m_body, bodyVector(conj, m_body));
}

Eigen::RowVector4d fieldHeadingJacobian(const Quat4& q, const Vec3& m_body, const Vec3& e) {
    const Quat4 conj(q(0), -q(1), -q(2), -q(3));
    // d(conj)/dq = diag(1, -1, -1, -1).
    Matrix34 de = bodyVectorJacobian(conj, m_body);
    de.rightCols<3>() *= -1.0;
    const double n2 = e.x() * e.x() + e.y() * e.y();
    return (e.x() * de.row(1) - e.y() * de.row(0)) / n2;
}

}  // namespace imuwb::ekf
