// SPDX-License-Identifier: GPL-3.0-or-later
// Analytic Jacobians of ekf_model.h against central differences.
#include <gtest/gtest.h>

#include "imuwb/fast_atan2.h"

#include "imuwb/ekf_model.h"

using namespace imuwb;
using namespace imuwb::ekf;

namespace {

template <int Rows, int Cols, class Fn>
Eigen::Matrix<double, Rows, Cols> numericJacobian(const Fn& fn,
                                                  const Eigen::Matrix<double, Cols, 1>& x) {
    constexpr double h = 1e-6;
    Eigen::Matrix<double, Rows, Cols> j;
    for (int c = 0; c < Cols; ++c) {
        Eigen::Matrix<double, Cols, 1> a = x, b = x;
        a(c) += h;
        b(c) -= h;
        j.col(c) = (fn(a) - fn(b)) / (2.0 * h);
    }
    return j;
}

State someState(double scale) {
    State x;
    x.head<4>() = toVector(Quat(Eigen::AngleAxisd(0.7, Vec3(0.3, -0.5, 0.8).normalized())));
    x.tail<3>() = Vec3(0.01, -0.02, 0.015) * scale;
    return x;
}

}  // namespace

TEST(EkfModel, ProductMatricesMatchQuaternionProduct) {
    const Quat4 q = toVector(Quat(0.5, 0.1, -0.7, 0.3).normalized());
    const Quat4 p = toVector(Quat(0.2, 0.9, 0.1, -0.4).normalized());
    const Quat4 qp = toVector(fromVector(q) * fromVector(p));
    EXPECT_TRUE((rightProductMatrix(p) * q).isApprox(qp, 1e-12));
    EXPECT_TRUE((leftProductMatrix(q) * p).isApprox(qp, 1e-12));
}

TEST(EkfModel, RotationIncrementJacobianMatchesNumeric) {
    for (const Vec3& theta : {Vec3(0.3, -0.1, 0.2), Vec3(1e-8, 2e-8, -1e-8), Vec3(2.0, 1.0, -1.5),
                              Vec3(0.05, -0.03, 0.02), Vec3(0.0577, 0.0577, 0.0577)}) {
        const auto fn = [](const Vec3& t) { return rotationIncrement(t); };
        const Matrix43 numeric = numericJacobian<4, 3>(fn, theta);
        EXPECT_TRUE(rotationIncrementJacobian(theta).isApprox(numeric, 1e-6))
            << "theta " << theta.transpose();
    }
}

TEST(EkfModel, SeriesAndClosedFormAgreeAtTheSwitch) {
    // Just below and above |theta| = 0.1 rad, where the power series hands over to sin/cos.
    const Vec3 dir = Vec3(1.0, -2.0, 0.5).normalized();
    const Vec3 below = dir * (0.1 - 1e-12), above = dir * (0.1 + 1e-12);
    EXPECT_LT((rotationIncrement(below) - rotationIncrement(above)).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LT(
        (rotationIncrementJacobian(below) - rotationIncrementJacobian(above)).cwiseAbs().maxCoeff(),
        1e-12);
    // And the series against the closed form at a mid angle.
    const Vec3 t = dir * 0.07;
    const double phi = t.norm();
    EXPECT_NEAR(rotationIncrement(t)(0), std::cos(phi / 2), 1e-16);
    EXPECT_NEAR(rotationIncrement(t)(1), std::sin(phi / 2) * t.x() / phi, 1e-16);
}

TEST(EkfModel, ProcessJacobianMatchesNumeric) {
    const Vec3 beta(0.01, 0.02, 0.005);
    for (double dt : {0.01, 0.001, 0.2}) {
        const State x = someState(1.0);
        const Vec3 gyro(0.8, -1.2, 0.4);
        const auto fn = [&](const State& s) { return propagateState(s, gyro, dt, beta); };
        const Matrix7 numeric = numericJacobian<7, 7>(fn, x);
        const Matrix7 analytic = processJacobian(x, gyro, dt, beta);
        EXPECT_LT((analytic - numeric).cwiseAbs().maxCoeff(), 1e-8) << "dt " << dt;
    }
}

TEST(EkfModel, BodyVectorIsInverseRotationAndJacobianMatchesNumeric) {
    const Quat q(Eigen::AngleAxisd(1.1, Vec3(1, 2, -1).normalized()));
    const Vec3 v(20.0, -3.0, 44.0);
    EXPECT_TRUE(bodyVector(toVector(q), v).isApprox(q.conjugate() * v, 1e-12));
    // Unnormalised q as the EKF's additive state has it.
    const Quat4 q4 = toVector(q) * 1.01;
    const auto fn = [&](const Quat4& s) { return bodyVector(s, v); };
    EXPECT_LT((bodyVectorJacobian(q4, v) - numericJacobian<3, 4>(fn, q4)).cwiseAbs().maxCoeff(),
              1e-6);
}

TEST(EkfModel, FieldHeadingJacobianMatchesNumeric) {
    const Quat q(Eigen::AngleAxisd(0.9, Vec3(-1, 0.5, 2).normalized()));
    const Vec3 m(10.0, 15.0, -30.0);
    const Quat4 q4 = toVector(q) * 0.98;
    const auto fn = [&](const Quat4& s) { return Eigen::Matrix<double, 1, 1>(fieldHeading(s, m)); };
    const Eigen::RowVector4d numeric = numericJacobian<1, 4>(fn, q4);
    EXPECT_LT((fieldHeadingJacobian(q4, m) - numeric).cwiseAbs().maxCoeff(), 1e-6);
    // A field that points along the estimated north has zero heading.
    const Vec3 north_field = q.conjugate() * Vec3(20.0, 0.0, 40.0);
    EXPECT_NEAR(fieldHeading(toVector(q), north_field), 0.0, 1e-12);
}

TEST(FastAtan2, AgreesWithTheLibraryEverywhere) {
    double worst = 0.0;
    for (int i = -400; i <= 400; ++i)
        for (int j = -400; j <= 400; ++j) {
            const double y = i * 0.0137, x = j * 0.0091;
            if (x == 0.0 && y == 0.0) continue;
            worst = std::max(worst, std::abs(imuwb::fastAtan2(y, x) - std::atan2(y, x)));
        }
    for (const double big : {1e-300, 1.0, 1e300})
        for (const double a : {0.0, 0.5, 1.0, 2.0, 3.14159}) {
            const double y = big * std::sin(a), x = big * std::cos(a);
            worst = std::max(worst, std::abs(imuwb::fastAtan2(y, x) - std::atan2(y, x)));
        }
    EXPECT_LT(worst, 6e-9);
    EXPECT_EQ(imuwb::fastAtan2(0.0, 0.0), 0.0);
}
