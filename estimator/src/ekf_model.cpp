// SPDX-License-Identifier: GPL-3.0-or-later
#include "imuwb/ekf_model.h"

#include <cmath>

namespace imuwb::ekf {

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
