// SPDX-License-Identifier: GPL-3.0-or-later
// ekf::batchUpdate (estimator/src/batch_update.h), the EKF's update in the tangent space of q,
// against the paper's 7-state update written out densely: P7 = T P T^T, H7 = H T^+, the gain
// A7 S^-1 shaped in quaternion space as the 7-state filter shaped it (a rotation about the
// earth's vertical: [0, 0, 0, 1] (x) q), the full Joseph form, x7 + K7 nu, then q / |q| with P7
// through (I - e e^T) / |q'|. Every gain shape, with and without the bias learned, and updates
// large enough that the normalisation's Jacobian matters: the robust filter's heading-only
// magnetometer, tilt-only accelerometer, rest update and doubted updates take these paths, and
// test_ekf_reference runs only the paper's filter beside its dense reference.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <random>

#include "batch_update.h"

using namespace imuwb;

namespace {

using Matrix76 = Eigen::Matrix<double, 7, 6>;
using Matrix6 = Eigen::Matrix<double, 6, 6>;

// T = diag(tangentBasis(q) / 2, I): error state -> 7-state (attitude_ekf_state.h).
Matrix76 tangentMap(const ekf::Quat4& q) {
    Matrix76 t = Matrix76::Zero();
    t.topLeftCorner<4, 3>() = 0.5 * ekf::tangentBasis(q);
    t.bottomRightCorner<3, 3>().setIdentity();
    return t;
}

// The 6 x 6 error covariance <-> its padded 8 x 8 storage (rows 0-2 and 4-6).
ErrorCovariance padded(const Matrix6& p) {
    ErrorCovariance out = ErrorCovariance::Zero();
    out.block<3, 3>(0, 0) = p.topLeftCorner<3, 3>();
    out.block<3, 3>(0, 4) = p.topRightCorner<3, 3>();
    out.block<3, 3>(4, 0) = p.bottomLeftCorner<3, 3>();
    out.block<3, 3>(4, 4) = p.bottomRightCorner<3, 3>();
    return out;
}

Matrix6 unpadded(const ErrorCovariance& p) {
    Matrix6 out;
    out << p.block<3, 3>(0, 0), p.block<3, 3>(0, 4), p.block<3, 3>(4, 0), p.block<3, 3>(4, 4);
    return out;
}

struct SevenState {
    ekf::State x;
    ekf::Matrix7 p;
};

// The paper's update of [q, b] as the 7-state filter did it (session 19's batch_update.h, in
// dense textbook form).
template <int K>
SevenState denseUpdate(const ekf::State& x, const ekf::Matrix7& p7,
                       const Eigen::Matrix<double, K, 7>& h7, const Eigen::Matrix<double, K, K>& r,
                       const Eigen::Matrix<double, K, 1>& nu, ekf::GainShape shape,
                       bool learn_bias) {
    const Eigen::Matrix<double, K, K> s = h7 * p7 * h7.transpose() + r;
    Eigen::Matrix<double, 7, K> k = p7 * h7.transpose() * s.inverse();
    const ekf::Quat4 q = x.head<4>();
    const ekf::Quat4 v(-q(3), -q(2), q(1), q(0));  // [0, 0, 0, 1] (x) q, unit
    const Vec3 vertical_body = ekf::fromVector(q).toRotationMatrix().row(2).transpose();
    for (int j = 0; j < K; ++j) {
        const ekf::Quat4 kq = k.col(j).template head<4>();
        const Vec3 kb = k.col(j).template tail<3>();
        const ekf::Quat4 kq_heading = v * v.dot(kq);
        const Vec3 kb_vertical = vertical_body * vertical_body.dot(kb);
        if (shape == ekf::GainShape::HeadingOnly) {
            k.col(j) << kq_heading, kb_vertical;
        } else if (shape == ekf::GainShape::TiltOnly) {
            k.col(j) << kq - kq_heading, kb - kb_vertical;
        }
    }
    if (!learn_bias) k.template bottomRows<3>().setZero();
    const ekf::Matrix7 i_kh = ekf::Matrix7::Identity() - k * h7;
    SevenState out;
    out.p = i_kh * p7 * i_kh.transpose() + k * r * k.transpose();
    out.x = x + k * nu;
    const double n = out.x.head<4>().norm();
    out.x.head<4>() /= n;
    ekf::Matrix7 j = ekf::Matrix7::Identity();
    const ekf::Quat4 e = out.x.head<4>();
    j.topLeftCorner<4, 4>() = (Eigen::Matrix4d::Identity() - e * e.transpose()) / n;
    out.p = j * out.p * j.transpose();
    return out;
}

template <int K>
void compareOnce(std::mt19937& rng, ekf::GainShape shape, bool learn_bias, double scale) {
    std::normal_distribution<double> normal;
    const auto randomMatrix = [&](auto m) {
        for (int i = 0; i < m.rows(); ++i)
            for (int j = 0; j < m.cols(); ++j) m(i, j) = normal(rng);
        return m;
    };
    ekf::State x;
    x.head<4>() = randomMatrix(ekf::Quat4()).normalized();
    x.tail<3>() = 0.01 * randomMatrix(Vec3());
    // A covariance with attitude variances of (scale rad)^2 and correlations with the bias.
    const Matrix6 l = randomMatrix(Matrix6());
    Matrix6 p6 = l * l.transpose() + 0.1 * Matrix6::Identity();
    p6 *= scale * scale;
    // Rows in the error state (attitude and bias columns both: the rest update's are the bias's).
    const Eigen::Matrix<double, K, 6> h6 = randomMatrix(Eigen::Matrix<double, K, 6>());
    Eigen::Matrix<double, K, K> r = Eigen::Matrix<double, K, K>::Zero();
    for (int i = 0; i < K; ++i) r(i, i) = scale * scale * (0.5 + std::abs(normal(rng)));
    const Eigen::Matrix<double, K, 1> nu = scale * randomMatrix(Eigen::Matrix<double, K, 1>());

    // The filter's form.
    ErrorCovariance p = padded(p6);
    Eigen::Matrix<double, 8, K> h_padded_t = Eigen::Matrix<double, 8, K>::Zero();
    h_padded_t.template topRows<3>() = h6.template leftCols<3>().transpose();
    h_padded_t.template middleRows<3>(4) = h6.template rightCols<3>().transpose();
    const Eigen::Matrix<double, 8, K> a = p * h_padded_t;
    const Eigen::Matrix<double, K, K> s = h_padded_t.transpose() * a + r;
    ekf::State x_new = x;
    ekf::batchUpdate<K>(x_new, p, a, s, nu, shape, learn_bias);

    // The 7-state form: H7 = H T^+, T^+ = diag(2 Xi(q)^T, I) for unit q.
    const Matrix76 t = tangentMap(x.head<4>());
    Eigen::Matrix<double, K, 7> h7;
    h7.template leftCols<4>() =
        2.0 * h6.template leftCols<3>() * ekf::tangentBasis(x.head<4>()).transpose();
    h7.template rightCols<3>() = h6.template rightCols<3>();
    const SevenState dense =
        denseUpdate<K>(x, t * p6 * t.transpose(), h7, r, nu, shape, learn_bias);

    const Matrix76 t_new = tangentMap(x_new.head<4>());
    const ekf::Matrix7 p7_new = t_new * unpadded(p) * t_new.transpose();
    const std::string what = "K " + std::to_string(K) + ", shape " +
                             std::to_string(static_cast<int>(shape)) + ", learn_bias " +
                             std::to_string(learn_bias) + ", scale " + std::to_string(scale);
    // The filter normalises a q within 1e-6 of unit length by one Newton step, which leaves
    // 4e-13 at most (kNewtonNormalisationRange).
    EXPECT_LT((x_new - dense.x).cwiseAbs().maxCoeff(), 5e-13) << what;
    EXPECT_LT((p7_new - dense.p).norm(), 1e-11 * dense.p.norm()) << what;
    // The padding stays exactly zero.
    EXPECT_EQ(p.row(3).cwiseAbs().maxCoeff(), 0.0) << what;
    EXPECT_EQ(p.row(7).cwiseAbs().maxCoeff(), 0.0) << what;
    EXPECT_EQ(p.col(3).cwiseAbs().maxCoeff(), 0.0) << what;
    EXPECT_EQ(p.col(7).cwiseAbs().maxCoeff(), 0.0) << what;
}

}  // namespace

TEST(BatchUpdate, EqualsTheSevenStateUpdateForEveryGainShape) {
    std::mt19937 rng(20261221);
    using ekf::GainShape;
    // scale: the attitude's standard deviation [rad]; at 0.3 an update turns q by tenths of a
    // radian and |q'| departs from 1 by percent (the normalisation's Jacobian matters).
    for (const double scale : {0.01, 0.3}) {
        for (int trial = 0; trial < 20; ++trial) {
            for (const bool learn_bias : {true, false}) {
                compareOnce<1>(rng, GainShape::Full, learn_bias, scale);
                compareOnce<1>(rng, GainShape::HeadingOnly, learn_bias, scale);
                compareOnce<2>(rng, GainShape::Full, learn_bias, scale);
                compareOnce<2>(rng, GainShape::TiltOnly, learn_bias, scale);
                compareOnce<3>(rng, GainShape::Full, learn_bias, scale);
            }
        }
    }
}
