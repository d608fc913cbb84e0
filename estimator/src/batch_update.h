// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// The attitude EKF's measurement update (attitude_ekf.h): a batch of K scalar measurements with
// diagonal noise, any gain shape, the Joseph form, then q / |q| with P taken through the
// normalisation's Jacobian, all as one low-rank change of P.
//
// With A = P H^T (8 x K), S = H A + R (K x K) and the gain K_g (the Kalman gain A S^-1, or its
// projection, GainShape), the Joseph form (I - K_g H) P (I - K_g H)^T + K_g R K_g^T is
//   P' = P + K_g B^T - A K_g^T,  B = K_g S - A
// (B = 0 for the Kalman gain), valid for any gain. Then x' = x + K_g nu, e = [q' / |q'|; 0], and
// with w = P' e, c = w - (e^T w / 2) e, the normalisation's (I - e e^T) P' (I - e e^T) is
// P' - e c^T - c e^T, the quaternion rows and columns then divided by |q'|. P e is needed only
// as P (q' - q) / |q'|: P q = 0 holds before the update (it is what the last normalisation
// left). So P changes by one product of an 8 x (2K + 2) and a (2K + 2) x 8 matrix and two
// scalings; for K = 2 that is a fifth of the work of two sequential rank-one Joseph updates
// followed by a separate projection. With the Kalman gain itself (full shape, bias learned) B
// is 0 to rounding and its terms are dropped: rank K + 2 (every full-shape update that learns
// the bias; 2-6 % fewer instructions per sample, docs/estimator.md).

#include <Eigen/Core>
#include <cmath>

#include "imuwb/attitude_ekf_state.h"
#include "imuwb/ekf_model.h"

namespace imuwb::ekf {

// Kalman gain as it is, or projected onto / away from rotations about the earth's vertical
// (and the bias about the body's axis along it): HeadingOnly for a magnetometer that must not
// tilt the estimate, TiltOnly for an accelerometer that must not turn its heading.
enum class GainShape { Full, HeadingOnly, TiltOnly };

// After a normal update |q|^2 - 1 is below this; one Newton step for 1/sqrt then leaves an
// error below 4e-13.
inline constexpr double kNewtonNormalisationRange = 1e-6;

// P <- (P + U V^T) with the quaternion rows and columns times 1/|q'| (inv_n), column by column:
// each column one small matrix-vector product of whole registers (measured with callgrind:
// Eigen's generic 8 x 6 by 6 x 8 product costs twice as much, hand-written vector loops more
// too).
template <int Rank>
EIGEN_ALWAYS_INLINE void addLowRankAndScale(PaddedCovariance& p,
                                            const Eigen::Matrix<double, 8, Rank>& u,
                                            const Eigen::Matrix<double, Rank, 8>& v, double inv_n) {
    const PaddedVector scale =
        (PaddedVector() << inv_n, inv_n, inv_n, inv_n, 1.0, 1.0, 1.0, 1.0).finished();
    for (int j = 0; j < 4; ++j) p.col(j) = (p.col(j) + u * v.col(j)).cwiseProduct(scale) * inv_n;
    for (int j = 4; j < 8; ++j) p.col(j) = (p.col(j) + u * v.col(j)).cwiseProduct(scale);
}

template <int K>
void batchUpdate(State& x, PaddedCovariance& p, const Eigen::Matrix<double, 8, K>& a,
                 const Eigen::Matrix<double, K, K>& s, const Eigen::Matrix<double, K, 1>& nu,
                 GainShape shape, bool learn_bias) {
    using Gain = Eigen::Matrix<double, 8, K>;
    Gain k;
    if constexpr (K == 1) {
        k = a * (1.0 / s(0, 0));
    } else {
        k = a * s.inverse();
    }
    if (shape != GainShape::Full) {
        // v: the direction in quaternion space of a rotation about the earth's vertical,
        // d/d(angle) of q_z(angle) (x) q = 1/2 [0,0,0,1] (x) q, of length |q|/2 (|q| = 1: the
        // last update normalised it); vertical_body: the earth's vertical in body axes (the
        // third row of C(q), unit for unit q), the axis of the only rate a heading can observe.
        const Quat4 q = x.head<4>();
        const Quat4 v(-q(3), -q(2), q(1), q(0));
        const Vec3 vertical_body(2.0 * (q(1) * q(3) - q(0) * q(2)),
                                 2.0 * (q(2) * q(3) + q(0) * q(1)),
                                 q(0) * q(0) - q(1) * q(1) - q(2) * q(2) + q(3) * q(3));
        for (int j = 0; j < K; ++j) {
            const Quat4 kq_heading = v * v.dot(k.col(j).template head<4>());
            const Vec3 kb = k.col(j).template segment<3>(4);
            const Vec3 kb_vertical = vertical_body * vertical_body.dot(kb);
            if (shape == GainShape::HeadingOnly) {
                k.col(j).template head<4>() = kq_heading;
                k.col(j).template segment<3>(4) = kb_vertical;
            } else {
                k.col(j).template head<4>() -= kq_heading;
                k.col(j).template segment<3>(4) = kb - kb_vertical;
            }
        }
    }
    if (!learn_bias) k.template middleRows<3>(4).setZero();

    const PaddedVector dx = k * nu;
    const Quat4 dq = dx.head<4>();
    x += dx.head<7>();
    const double n2 = x.head<4>().squaredNorm();
    const double inv_n =
        std::abs(n2 - 1.0) < kNewtonNormalisationRange ? 0.5 * (3.0 - n2) : 1.0 / std::sqrt(n2);
    x.head<4>() *= inv_n;
    PaddedVector e = PaddedVector::Zero();
    e.head<4>() = x.head<4>();
    // P e = P (q' - q) / |q'| = P dq / |q'|.
    const PaddedVector p_e = (p.template leftCols<4>() * dq) * inv_n;
    if (shape == GainShape::Full && learn_bias) {
        // The Kalman gain itself: B = K_g S - A is 0 (to rounding), and the Joseph form is
        // P' = P - A K_g^T, a change of rank K. w = P' e = P e - A (K_g^T e);
        // P += U V^T with U = [-A, -e, -c], V^T = [K_g, c, e]^T.
        const PaddedVector w = p_e - a * (k.transpose() * e);
        const PaddedVector c = w - (0.5 * e.dot(w)) * e;
        Eigen::Matrix<double, 8, K + 2> u;
        u.template leftCols<K>() = -a;
        u.col(K) = -e;
        u.col(K + 1) = -c;
        Eigen::Matrix<double, K + 2, 8> v;
        v.template topRows<K>() = k.transpose();
        v.row(K) = c.transpose();
        v.row(K + 1) = e.transpose();
        addLowRankAndScale(p, u, v, inv_n);
        return;
    }
    const Gain b = k * s - a;
    // w = P' e = P e + K_g (B^T e) - A (K_g^T e).
    const PaddedVector w = p_e + k * (b.transpose() * e) - a * (k.transpose() * e);
    const PaddedVector c = w - (0.5 * e.dot(w)) * e;
    // P += U V^T, U = [K_g, -A, -e, -c], V^T = [B, K_g, c, e]^T.
    constexpr int kRank = 2 * K + 2;
    Eigen::Matrix<double, 8, kRank> u;
    u.template leftCols<K>() = k;
    u.template middleCols<K>(K) = -a;
    u.col(2 * K) = -e;
    u.col(2 * K + 1) = -c;
    Eigen::Matrix<double, kRank, 8> v;
    v.template topRows<K>() = b.transpose();
    v.template middleRows<K>(K) = k.transpose();
    v.row(2 * K) = c.transpose();
    v.row(2 * K + 1) = e.transpose();
    addLowRankAndScale(p, u, v, inv_n);
}

}  // namespace imuwb::ekf
