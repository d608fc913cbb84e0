// SPDX-License-Identifier: GPL-3.0-or-later
#include "imuwb/attitude_ekf.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace imuwb {

using ekf::Matrix7;
using ekf::Quat4;

namespace {

constexpr double kReferenceDt_s = 0.01;  // noise parameters are stated at 100 Hz

// Per-sample variance at step dt for a standard deviation stated at 100 Hz.
double scaledVariance(double sigma_at_100hz, double dt_s) {
    return sigma_at_100hz * sigma_at_100hz * (kReferenceDt_s / dt_s);
}

double wrapAngle(double a) { return std::remainder(a, 2.0 * std::numbers::pi); }

// The quaternion-space covariance of a small rotation with isotropic angle variance
// sigma^2: (sigma^2 / 4) (I - q q^T) for unit q.
Eigen::Matrix4d attitudeCovariance(const Quat4& q, double angle_variance) {
    return 0.25 * angle_variance * (Eigen::Matrix4d::Identity() - q * q.transpose());
}

// Rotation about the earth's vertical, applied on the earth side: q <- q_z(angle) (x) q.
Eigen::Matrix4d earthYawMatrix(double angle_rad) {
    return ekf::leftProductMatrix(
        Quat4(std::cos(0.5 * angle_rad), 0.0, 0.0, std::sin(0.5 * angle_rad)));
}

}  // namespace

AttitudeEkf::AttitudeEkf(const AttitudeEkfConfig& config) : config_(config), gate_(config.gate) {
    reset();
}

void AttitudeEkf::reset() {
    gate_.reset();
    rejections_ = {};
    initialised_ = false;
    x_.setZero();
    x_(0) = 1.0;
    p_.setZero();
    time_s_ = 0.0;
    steps_since_projection_ = 0;
    cached_dt_s_ = -1.0;
    norm_peak_mps2_ = 0.0;
    jerk_peak_mps3_ = 0.0;
    previous_acc_mps2_.setZero();
    lowpass_acc_mps2_.setZero();
    strapdown_q_ = Quat4(1.0, 0.0, 0.0, 0.0);
    strapdown_acc_mps2_.setZero();
    strapdown_started_ = false;
    gravity_mps2_ = kStandardGravity_mps2;
    reference_known_ = config_.mag_reference_ned_uT.has_value();
    mag_reference_uT_ = config_.mag_reference_ned_uT.value_or(Vec3::Zero());
    learn_sum_uT_.setZero();
    learn_acc_norm_sum_ = 0.0;
    learn_time_s_ = 0.0;
    learn_count_ = 0;
    mag_disturbed_ = false;
    disturbed_time_s_ = 0.0;
    disturbed_mean_uT_.setZero();
    disturbed_norm_mean_ = 0.0;
    disturbed_norm_var_ = 0.0;
    rest_duration_s_ = 0.0;
    rest_acc_mean_mps2_.setZero();
}

void AttitudeEkf::setConfig(const AttitudeEkfConfig& config) {
    cached_dt_s_ = -1.0;
    const bool reference_changed = config.mag_reference_ned_uT != config_.mag_reference_ned_uT;
    config_ = config;
    gate_ = SampleGate(config.gate);
    if (reference_changed && config.mag_reference_ned_uT) {
        mag_reference_uT_ = *config.mag_reference_ned_uT;
        reference_known_ = true;
    }
}

std::optional<Vec3> AttitudeEkf::magneticReference_uT() const {
    if (!reference_known_) return std::nullopt;
    return mag_reference_uT_;
}

bool AttitudeEkf::update(const ImuSample& s) {
    const GatedSample g = gate_.check(s, rejections_);
    if (!g.accepted) return false;
    if (!initialised_) {
        if (g.acc_usable) {
            initialise(s);
            if (g.mag_usable && !reference_known_) learnReference(s.mag_uT, 0.0);
        }
        return true;
    }
    const double dt = g.dt_s;
    // A last line of defence: an update that would make the state non-finite is undone (the
    // covariance restarts from its initial value; copying it every sample would cost more).
    const ekf::State x_before = x_;
    const bool guard = g.gyro_saturated && config_.robust.gyro_saturation_guard;
    predict(s.gyro_radps, dt, guard);
    // The strapdown frame of the accelerometer low-pass followed the clipped rate: restart it.
    if (guard) strapdown_started_ = false;
    if (g.acc_usable) updateAccelerometer(inertialLowpass(s.acc_mps2, dt), dt);
    if (g.mag_usable) {
        if (!reference_known_) {
            learnReference(s.mag_uT, dt);
        } else if (!config_.robust.mag_disturbance_gate || !magneticallyDisturbed(s.mag_uT, dt)) {
            if (config_.robust.mag_heading_only) {
                updateHeading(s.mag_uT, dt);
            } else {
                updateMagnetometer(s.mag_uT, dt);
            }
        }
    }
    if (config_.robust.rest_bias_update) updateRest(s, dt);
    renormalise();
    // A sum is NaN or Inf if any term is (or if it overflows, which is a fault as well).
    if (!std::isfinite(x_.sum() + p_.sum())) {
        x_ = x_before;
        resetCovariance();
        ++rejections_.numeric_faults;
    }
    time_s_ += dt;
    return true;
}

void AttitudeEkf::initialise(const ImuSample& s) {
    Quat q = attitudeFromAcc(s.acc_mps2);
    if (s.mag_uT.norm() > config_.gate.min_vector_norm &&
        s.acc_mps2.normalized().cross(s.mag_uT.normalized()).norm() > 0.1) {
        q = attitudeFromAccMag(s.acc_mps2, s.mag_uT);
        // TRIAD puts the field's horizontal part on +X; a given reference may point elsewhere.
        if (reference_known_) {
            const double offset = std::atan2(mag_reference_uT_.y(), mag_reference_uT_.x());
            q = Quat(Eigen::AngleAxisd(offset, Vec3::UnitZ())) * q;
        }
    }
    x_.head<4>() = ekf::toVector(q.normalized());
    x_.tail<3>().setZero();
    resetCovariance();
    previous_acc_mps2_ = s.acc_mps2;
    lowpass_acc_mps2_ = s.acc_mps2;
    rest_acc_mean_mps2_ = s.acc_mps2;
    initialised_ = true;
}

void AttitudeEkf::resetCovariance() {
    p_.setZero();
    p_.topLeftCorner<4, 4>() = attitudeCovariance(
        x_.head<4>(), config_.initial_attitude_sigma_rad * config_.initial_attitude_sigma_rad);
    p_.block<3, 3>(4, 4).diagonal().setConstant(config_.initial_bias_sigma_radps *
                                                config_.initial_bias_sigma_radps);
}

void AttitudeEkf::predict(const Vec3& gyro, double dt, bool saturated) {
    const Quat4 q = x_.head<4>();
    const Vec3 theta = (gyro - x_.tail<3>()) * dt;
    Quat4 dq;
    ekf::Matrix43 ddq;
    ekf::rotationIncrementWithJacobian(theta, dq, ddq);
    const Eigen::Matrix4d a = ekf::rightProductMatrix(dq);
    const ekf::Matrix43 b = -dt * ekf::leftProductMatrix(q) * ddq;
    // exp(-beta dt) and the kinetic decay only change with dt (constant at a fixed rate).
    // Relative tolerance: t_k - t_{k-1} of a fixed-rate stream differs in the last bits.
    if (std::abs(dt - cached_dt_s_) > 1e-9 * dt) {
        cached_dt_s_ = dt;
        cached_bias_decay_ = (-config_.bias_beta_per_s * dt).array().exp().matrix();
        cached_kinetic_decay_ = std::exp(-dt / config_.kinetic.memory_s);
        cached_bias_noise_ = config_.bias_sigma_radps.cwiseAbs2().cwiseProduct(
            Vec3::Ones() - cached_bias_decay_.cwiseAbs2());
    }
    const Vec3& d = cached_bias_decay_;

    x_.head<4>() = a * q;
    if (config_.robust.acc_inertial_lowpass_s > 0.0)
        strapdown_q_ = (ekf::rightProductMatrix(dq) * strapdown_q_).normalized();
    x_.tail<3>() = d.cwiseProduct(x_.tail<3>());

    // P <- F P F^T with F = [[A, B], [0, D]], D diagonal (block form of the same product).
    const Eigen::Matrix4d pqq = p_.topLeftCorner<4, 4>();
    const ekf::Matrix43 pqb = p_.block<4, 3>(0, 4);
    const Eigen::Matrix3d pbb = p_.block<3, 3>(4, 4);
    const Eigen::Matrix4d xq = a * pqq + b * pqb.transpose();
    const ekf::Matrix43 yq = a * pqb + b * pbb;
    p_.topLeftCorner<4, 4>().noalias() = xq * a.transpose() + yq * b.transpose();
    p_.block<4, 3>(0, 4) = yq * d.asDiagonal();
    p_.block<3, 4>(4, 0) = p_.block<4, 3>(0, 4).transpose();
    p_.block<3, 3>(4, 4) = pbb.cwiseProduct(d * d.transpose());

    // Q: the rate's white noise enters the quaternion through 1/2 q (x) [0, n] (angle variance
    // N^2 dt), the bias noise through G = [0; I] with the exact Gauss-Markov discrete variance
    // sigma^2 (1 - exp(-2 beta dt)).
    const double n = config_.gyro_noise_density_radps_sqrthz;
    double angle_variance = n * n * dt;
    if (saturated) {
        angle_variance += config_.robust.saturation_attitude_noise_rad *
                          config_.robust.saturation_attitude_noise_rad;
    }
    // |A q| = |q| = 1: A is the product with a unit quaternion.
    const Quat4 qn = x_.head<4>();
    p_.topLeftCorner<4, 4>() += attitudeCovariance(qn, angle_variance);
    p_.block<3, 3>(4, 4).diagonal() += cached_bias_noise_;
}

// Joseph form (I - k h) P (I - k h)^T + k r k^T for a scalar measurement, expanded for the
// rank-one case: P + s k k^T - k a^T - a k^T with a = P h^T and s = h P h^T + r. It is valid
// for any gain k (the heading-only gain is not the optimal one) and first-order insensitive to
// errors in k. Written as P + k (s k - a)^T - a k^T: two dense rank-one updates. P is made
// exactly symmetric again once per sample (renormalise()).
void AttitudeEkf::josephUpdate(PaddedCovariance& p, const PaddedVector& k, const PaddedVector& a,
                               double s) {
    // Two dense rank-one updates over whole SIMD registers (Eigen's outer-product kernels; a
    // fused hand-written loop was measured slower, docs/estimator.md).
    const PaddedVector b = s * k - a;
    p.noalias() += k * b.transpose();
    p.noalias() -= a * k.transpose();
}

template <AttitudeEkf::GainShape kShape>
void AttitudeEkf::scalarUpdateOnAttitude(const Eigen::RowVector4d& h, double innovation, double r) {
    // a = P h^T with h non-zero on the quaternion only: four whole-column FMAs.
    const PaddedVector a =
        p_.col(0) * h(0) + p_.col(1) * h(1) + p_.col(2) * h(2) + p_.col(3) * h(3);
    const double s = h.dot(a.head<4>()) + r;
    PaddedVector k = a * (1.0 / s);
    if constexpr (kShape != GainShape::Full) {
        // v: direction in quaternion space of a rotation about the earth's vertical,
        // d/d(angle) of q_z(angle) (x) q = 1/2 [0,0,0,1] (x) q; vertical_body: the earth's
        // vertical in body axes, the axis of the only rate a heading can observe.
        const Quat4 q = x_.head<4>();
        const Quat4 v(-q(3), -q(2), q(1), q(0));
        const Vec3 vertical_body = ekf::bodyVector(q, Vec3::UnitZ()).normalized();
        const Vec3 kb = k.segment<3>(4);
        const Vec3 kb_vertical = vertical_body * vertical_body.dot(kb);
        const Quat4 kq_heading = v * (v.dot(k.head<4>()) / v.squaredNorm());
        if constexpr (kShape == GainShape::HeadingOnly) {
            // A disturbed field can neither tilt the estimate nor teach a roll or pitch bias.
            k.head<4>() = kq_heading;
            k.segment<3>(4) = kb_vertical;
        } else {
            // Kinetic acceleration cannot leak into the heading or the vertical-rate bias.
            k.head<4>() -= kq_heading;
            k.segment<3>(4) = kb - kb_vertical;
        }
    }
    josephUpdate(p_, k, a, s);
    x_ += k.head<7>() * innovation;
}

void AttitudeEkf::scalarUpdateOnBias(int axis, double innovation, double r) {
    const int i = 4 + axis;
    const PaddedVector a = p_.col(i);
    const double s = p_(i, i) + r;
    const PaddedVector k = a * (1.0 / s);
    josephUpdate(p_, k, a, s);
    x_ += k.head<7>() * innovation;
}

Vec3 AttitudeEkf::inertialLowpass(const Vec3& f, double dt) {
    const double tau = config_.robust.acc_inertial_lowpass_s;
    if (!(tau > 0.0)) return f;
    const Quat q = ekf::fromVector(strapdown_q_);
    const Vec3 f_inertial = q * f;
    if (!strapdown_started_) {
        strapdown_acc_mps2_ = f_inertial;
        strapdown_started_ = true;
    }
    strapdown_acc_mps2_ += (dt / (tau + dt)) * (f_inertial - strapdown_acc_mps2_);
    return q.conjugate() * strapdown_acc_mps2_;
}

void AttitudeEkf::updateAccelerometer(const Vec3& f, double dt) {
    const double norm_error = std::abs(f.norm() - gravity_mps2_);
    const Vec3 previous_lowpass = lowpass_acc_mps2_;
    lowpass_acc_mps2_ += (dt / (config_.kinetic.lowpass_s + dt)) * (f - lowpass_acc_mps2_);
    const double decay = cached_kinetic_decay_;
    norm_peak_mps2_ =
        std::max(std::abs(lowpass_acc_mps2_.norm() - gravity_mps2_), norm_peak_mps2_ * decay);
    if (config_.kinetic.jerk_gain_s > 0.0) {
        jerk_peak_mps3_ =
            std::max((lowpass_acc_mps2_ - previous_lowpass).norm() / dt, jerk_peak_mps3_ * decay);
    }
    previous_acc_mps2_ = f;

    if (config_.robust.acc_gate && norm_error > config_.robust.acc_gate_mps2) return;

    double sigma2 = config_.acc_noise_mps2 * config_.acc_noise_mps2;
    if (config_.kinetic.enabled) {
        const double en = config_.kinetic.norm_gain * norm_peak_mps2_;
        const double ej = config_.kinetic.jerk_gain_s * jerk_peak_mps3_;
        sigma2 += en * en + ej * ej;
    }
    const double r = sigma2 * (kReferenceDt_s / dt);

    updateBodyVector(f, Vec3(0.0, 0.0, -gravity_mps2_), r, config_.robust.acc_tilt_only);
}

void AttitudeEkf::updateBodyVector(const Vec3& z, const Vec3& v_earth, double r, bool tilt_only) {
    const Quat4 q0 = x_.head<4>();
    const ekf::Matrix34 h = ekf::bodyVectorJacobian(q0, v_earth);
    // h(q) is homogeneous of degree 2 in q, so h(q) = 1/2 H(q) q (Euler's theorem).
    const Vec3 predicted = 0.5 * (h * q0);
    // The measurement is processed in the basis (u1, u2, p) with p along the prediction; R is
    // isotropic (r I), so the rotated noise is still r I. The row along p is
    // d|h|/dq = 2 |v| q^T, and P q = 0 holds exactly (Q, F and renormalise() keep the covariance
    // orthogonal to q), so that row has zero gain: dropping it is exact and saves a third of the
    // update. The two remaining rows are sequential scalar updates with H held at the prior,
    // which equals one batch update; each innovation is corrected by the change already made.
    // u1, u2 are orthogonal to p but not normalised (no square root on the hot path): a row
    // u^T (z - h) has variance |u|^2 r.
    const Vec3& p = predicted;
    const Vec3 axis = std::abs(p.x()) < 0.9 * p.norm() ? Vec3::UnitX() : Vec3::UnitY();
    const Vec3 u1 = axis.cross(p);
    const Vec3 u2 = p.cross(u1);
    const Vec3 innovation = z - predicted;
    for (const Vec3* u : {&u1, &u2}) {
        const Eigen::RowVector4d hu = u->transpose() * h;
        const double nu = u->dot(innovation) - hu.dot(x_.head<4>() - q0);
        const double ru = r * u->squaredNorm();
        if (tilt_only)
            scalarUpdateOnAttitude<GainShape::TiltOnly>(hu, nu, ru);
        else
            scalarUpdateOnAttitude<GainShape::Full>(hu, nu, ru);
    }
}

void AttitudeEkf::updateMagnetometer(const Vec3& m, double dt) {
    updateBodyVector(m, mag_reference_uT_, scaledVariance(config_.mag_noise_uT, dt), false);
}

void AttitudeEkf::updateHeading(const Vec3& m, double dt) {
    const Quat4 q = x_.head<4>();
    const Vec3 e = ekf::fromVector(q).normalized() * m;
    // A nearly vertical field has no usable heading.
    if (e.head<2>().norm() < 0.15 * e.norm()) return;
    const double reference_heading = std::atan2(mag_reference_uT_.y(), mag_reference_uT_.x());
    const double psi = wrapAngle(ekf::fieldHeading(q, m) - reference_heading);
    const double r = scaledVariance(config_.robust.heading_noise_rad, dt);
    scalarUpdateOnAttitude<GainShape::HeadingOnly>(ekf::fieldHeadingJacobian(q, m), -psi, r);
}

void AttitudeEkf::learnReference(const Vec3& m, double dt) {
    const Quat q = attitude().normalized();
    learn_sum_uT_ += q * m;
    learn_acc_norm_sum_ += previous_acc_mps2_.norm();
    learn_time_s_ += dt;
    ++learn_count_;
    if (learn_time_s_ < config_.learn_duration_s) return;

    const Vec3 mean = learn_sum_uT_ / learn_count_;
    // The field's horizontal direction defines magnetic north: turn the estimate so that it
    // lies on +X and the reference has the paper's form (m_n, 0, m_d).
    const double heading = std::atan2(mean.y(), mean.x());
    const Eigen::Matrix4d turn = earthYawMatrix(-heading);
    x_.head<4>() = turn * x_.head<4>();
    p_.topLeftCorner<4, 4>() = turn * p_.topLeftCorner<4, 4>() * turn.transpose();
    p_.block<4, 3>(0, 4) = turn * p_.block<4, 3>(0, 4);
    p_.block<3, 4>(4, 0) = p_.block<4, 3>(0, 4).transpose();
    mag_reference_uT_ = Vec3(mean.head<2>().norm(), 0.0, mean.z());
    reference_known_ = true;

    // The local |g| seen by this accelerometer (scale errors included), kept close to standard
    // gravity so that a start in motion cannot teach a wrong value.
    const double g = learn_acc_norm_sum_ / learn_count_;
    gravity_mps2_ = std::clamp(g, 0.95 * kStandardGravity_mps2, 1.05 * kStandardGravity_mps2);
}

bool AttitudeEkf::magneticallyDisturbed(const Vec3& m, double dt) {
    const RobustExtensions& cfg = config_.robust;
    const Vec3 e = attitude().normalized() * m;
    const double ref_norm = mag_reference_uT_.norm();
    const double norm_error = e.norm() / ref_norm - 1.0;
    const double dip = std::atan2(e.z(), e.head<2>().norm());
    const double ref_dip = std::atan2(mag_reference_uT_.z(), mag_reference_uT_.head<2>().norm());
    const bool disturbed = std::abs(norm_error) > cfg.mag_norm_tolerance ||
                           std::abs(dip - ref_dip) > cfg.mag_dip_tolerance_rad;
    mag_disturbed_ = disturbed;
    if (!disturbed) {
        disturbed_time_s_ = 0.0;
        return false;
    }
    ++rejections_.mag_disturbed;
    // Track the disturbed field; if it stays steady (norm within the tolerance of its own mean)
    // long enough, it is the new normal and becomes the reference.
    if (disturbed_time_s_ == 0.0) {
        disturbed_mean_uT_ = e;
        disturbed_norm_mean_ = e.norm();
        disturbed_norm_var_ = 0.0;
    }
    disturbed_time_s_ += dt;
    const double alpha = std::min(1.0, dt / 2.0);
    disturbed_mean_uT_ += alpha * (e - disturbed_mean_uT_);
    const double dn = e.norm() - disturbed_norm_mean_;
    disturbed_norm_mean_ += alpha * dn;
    disturbed_norm_var_ = (1.0 - alpha) * (disturbed_norm_var_ + alpha * dn * dn);
    const bool steady =
        std::sqrt(disturbed_norm_var_) < 0.5 * cfg.mag_norm_tolerance * disturbed_norm_mean_;
    if (!steady) {
        disturbed_time_s_ = dt;
    } else if (disturbed_time_s_ >= cfg.mag_new_reference_after_s) {
        mag_reference_uT_ = disturbed_mean_uT_;
        disturbed_time_s_ = 0.0;
        mag_disturbed_ = false;
    }
    return true;
}

void AttitudeEkf::updateRest(const ImuSample& s, double dt) {
    const RobustExtensions& cfg = config_.robust;
    const double alpha = std::min(1.0, dt / 0.5);
    rest_acc_mean_mps2_ += alpha * (s.acc_mps2 - rest_acc_mean_mps2_);
    const Vec3 rate = s.gyro_radps - x_.tail<3>();
    const bool still = rate.norm() < cfg.rest_gyro_threshold_radps &&
                       std::abs(s.acc_mps2.norm() - gravity_mps2_) < cfg.rest_acc_threshold_mps2 &&
                       (s.acc_mps2 - rest_acc_mean_mps2_).norm() < cfg.rest_acc_threshold_mps2;
    rest_duration_s_ = still ? rest_duration_s_ + dt : 0.0;
    if (!atRest()) return;
    const double r = scaledVariance(cfg.rest_bias_noise_radps, dt);
    for (int i = 0; i < 3; ++i) scalarUpdateOnBias(i, s.gyro_radps(i) - x_(4 + i), r);
}

void AttitudeEkf::renormalise() {
    // |q|^2 = 1 + e with e below 1e-6 after a normal update; one Newton step for 1/sqrt,
    // (3 - |q|^2) / 2, leaves an error below 4e-13 and needs no square root or division.
    const double n2 = x_.head<4>().squaredNorm();
    if (std::abs(n2 - 1.0) < 1e-6) {
        x_.head<4>() *= 0.5 * (3.0 - n2);
    } else {
        x_.head<4>() /= std::sqrt(n2);
    }
    // Each step changes |q| and breaks P q = 0 and the symmetry of P only at rounding level
    // (F, Q and the Joseph updates preserve both exactly), so the covariance projection below
    // runs every kCovarianceProjectionInterval samples; the quaternion is normalised every step.
    constexpr int kCovarianceProjectionInterval = 16;
    if (++steps_since_projection_ < kCovarianceProjectionInterval) return;
    steps_since_projection_ = 0;
    const double n = std::sqrt(n2);
    // Covariance through the normalisation q / |q|: J = (I - q q^T) / |q| with the unit q, as
    // the symmetric rank-two form J P J^T = (P - w q^T - q w^T + (q^T w) q q^T) / |q|^2,
    // w = P q, and J P_qb = (P_qb - q (q^T P_qb)) / |q|.
    const Quat4 q = x_.head<4>();
    const Eigen::Matrix4d pqq =
        0.5 * (p_.topLeftCorner<4, 4>() + p_.topLeftCorner<4, 4>().transpose());
    const Quat4 w = pqq * q;
    const double qw = q.dot(w), inv_n2 = 1.0 / (n * n);
    for (int j = 0; j < 4; ++j)
        for (int i = 0; i <= j; ++i) {
            const double v = (pqq(i, j) - w(i) * q(j) - q(i) * w(j) + qw * q(i) * q(j)) * inv_n2;
            p_(i, j) = v;
            p_(j, i) = v;
        }
    // The bias block and P_qb are symmetrised here (the updates keep them symmetric only up to
    // rounding).
    const ekf::Matrix43 pqb = 0.5 * (p_.block<4, 3>(0, 4) + p_.block<3, 4>(4, 0).transpose());
    const Eigen::RowVector3d qtp = q.transpose() * pqb;
    p_.block<4, 3>(0, 4) = (pqb - q * qtp) / n;
    p_.block<3, 4>(4, 0) = p_.block<4, 3>(0, 4).transpose();
    for (int j = 4; j < 7; ++j)
        for (int i = 4; i < j; ++i) p_(i, j) = p_(j, i) = 0.5 * (p_(i, j) + p_(j, i));
}

}  // namespace imuwb
