// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// The attitude EKF's measurement update (attitude_ekf.h) in the tangent space of q
// (attitude_ekf_state.h): a batch of K scalar measurements with diagonal noise, any gain shape,
// the Joseph form, then q / |q|, all of it exactly the paper's 7-state update.
//
// With H the rows in the error state [delta_theta, delta_b] (H = H7 T, H7 the 7-state's rows),
// A = P H^T (8 x K, padded as P), S = H A + R (K x K) and the gain K_g (the Kalman gain A S^-1, or
// its projection, GainShape), the Joseph form (I - K_g H) P (I - K_g H)^T + K_g R K_g^T is
//   P' = P + K_g B^T - A K_g^T,  B = K_g S - A
// (B = 0 for the Kalman gain, and P' = P - A K_g^T), valid for any gain. The state moves as the
// 7-state EKF's does, x7 + T K_g nu: q' = q + 1/2 q (x) [0, delta_theta] = q (x) [1, delta],
// delta = delta_theta / 2, then q' / |q'|. The 7-state EKF takes P7' through the
// normalisation's Jacobian J = (I - e e^T) / |q'|, e = q' / |q'|; with
// (I - e e^T) = Xi(e) Xi(e)^T (Xi = tangentBasis) and
// Xi(e)^T Xi(q) v = vec(e* (x) q (x) [0, v]) = (v - delta x v) / |q'|, J T(q) = T(e) M with
//   M = (I - [delta]x) / |q'|^2,  |q'|^2 = 1 + |delta|^2,
// so the attitude rows and columns of P are multiplied by M: the 7-state projection, exactly,
// with no rank-(K + 2) or (2K + 2) change of the 7-state form's padded 8 x 8 matrix.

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

// The kernels below take whole 4-row halves of P's columns (attitude_ekf_state.h).
static_assert(kAttitudeErrorRow == 0 && kBiasErrorRow == 4);

template <int K>
void batchUpdate(State& x, ErrorCovariance& p, const Eigen::Matrix<double, 8, K>& a,
                 const Eigen::Matrix<double, K, K>& s, const Eigen::Matrix<double, K, 1>& nu,
                 GainShape shape, bool learn_bias) {
    using Gain = Eigen::Matrix<double, 8, K>;
    Gain k;
    if constexpr (K == 1) {
        k = a * (1.0 / s(0, 0));
    } else {
        k = a * s.inverse();
    }
    const Quat4 q = x.head<4>();
    if (shape != GainShape::Full) {
        // A rotation about the earth's vertical is, in the body frame, one about the vertical's
        // body axes (the third row of C(q), unit for unit q), which is also the axis of the only
        // rate a heading can observe.
        const Vec3 vertical_body(2.0 * (q(1) * q(3) - q(0) * q(2)),
                                 2.0 * (q(2) * q(3) + q(0) * q(1)),
                                 q(0) * q(0) - q(1) * q(1) - q(2) * q(2) + q(3) * q(3));
        for (int j = 0; j < K; ++j) {
            const Vec3 k_attitude = k.col(j).template segment<3>(kAttitudeErrorRow);
            const Vec3 k_bias = k.col(j).template segment<3>(kBiasErrorRow);
            const Vec3 attitude_vertical = vertical_body * vertical_body.dot(k_attitude);
            const Vec3 bias_vertical = vertical_body * vertical_body.dot(k_bias);
            if (shape == GainShape::HeadingOnly) {
                k.col(j).template segment<3>(kAttitudeErrorRow) = attitude_vertical;
                k.col(j).template segment<3>(kBiasErrorRow) = bias_vertical;
            } else {
                k.col(j).template segment<3>(kAttitudeErrorRow) = k_attitude - attitude_vertical;
                k.col(j).template segment<3>(kBiasErrorRow) = k_bias - bias_vertical;
            }
        }
    }
    if (!learn_bias) k.template middleRows<3>(kBiasErrorRow).setZero();

    if (shape == GainShape::Full && learn_bias) {
        p.noalias() -= a * k.transpose();
    } else {
        const Gain b = k * s - a;
        p.noalias() += k * b.transpose();
        p.noalias() -= a * k.transpose();
    }

    const ErrorVector dx = k * nu;
    const Vec3 delta = 0.5 * dx.template segment<3>(kAttitudeErrorRow);
    const Quat4 q_new = q + tangentBasis(q) * delta;
    x.template tail<3>() += dx.template segment<3>(kBiasErrorRow);
    const double n2 = q_new.squaredNorm();
    const double inv_n =
        std::abs(n2 - 1.0) < kNewtonNormalisationRange ? 0.5 * (3.0 - n2) : 1.0 / std::sqrt(n2);
    x.template head<4>() = q_new * inv_n;
    // P <- diag(M, I) P diag(M, I)^T. First Q = P diag(M, I)^T, whose attitude column i is
    // sum_k M(i, k) P.col(k) (whole columns). The result is symmetric and its bias rows are Q's
    // (diag(M, I) leaves them), so its attitude-bias block is Q's bias-attitude block
    // transposed, and its attitude block M P_aa M^T = Q_aa^T M^T (P_aa is symmetric), the same
    // column sums of Q_aa^T, stored as they come. No matrix is built element by element (a
    // vector read of scalars just stored stalls on the store: 10 % of the update's time).
    const double c = inv_n * inv_n;
    const Vec3 cd = c * delta;
    const auto turn_columns = [c, &cd](auto& block) {
        const auto c0 = block.col(0).eval(), c1 = block.col(1).eval(), c2 = block.col(2).eval();
        block.col(0) = c * c0 + cd.z() * c1 - cd.y() * c2;
        block.col(1) = c * c1 - cd.z() * c0 + cd.x() * c2;
        block.col(2) = c * c2 + cd.y() * c0 - cd.x() * c1;
    };
    turn_columns(p);
    Eigen::Matrix4d attitude = p.template topLeftCorner<4, 4>().transpose();
    turn_columns(attitude);
    p.template topLeftCorner<4, 4>() = attitude;
    p.template topRightCorner<4, 4>() = p.template bottomLeftCorner<4, 4>().transpose();
}

}  // namespace imuwb::ekf
