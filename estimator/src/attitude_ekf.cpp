// SPDX-License-Identifier: GPL-3.0-or-later
#include "imuwb/attitude_ekf.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "batch_update.h"
#include "imuwb/fast_atan2.h"

namespace imuwb {

using ekf::Matrix7;
using ekf::Quat4;

namespace {

constexpr double kReferenceDt_s = 0.01;  // noise parameters are stated at 100 Hz
// TRIAD needs the field and gravity this far from parallel (sine of the angle, 5.7 deg).
constexpr double kMinTriadSine = 0.1;
// A step is "the same dt" within this relative tolerance: t_k - t_{k-1} of a fixed-rate
// stream differs in the last bits.
constexpr double kSameStepTolerance = 1e-9;
// Below this horizontal share of the field (8.6 deg from vertical) a heading is not usable.
constexpr double kMinHorizontalFieldShare = 0.15;
// The learned |g| stays within this fraction of standard gravity, so that a start in motion
// cannot teach a wrong value (5 % covers any accelerometer's scale error after calibration).
constexpr double kGravityLearningMargin = 0.05;
// The disturbed field's mean and norm variance are tracked with this time constant [s].
constexpr double kDisturbanceTrackingTau_s = 2.0;
// A field is "steady" when its earth-frame vector's spread is below this share of the norm
// tolerance (times its norm).
constexpr double kSteadyShareOfNormTolerance = 0.5;
// The earth field is learned from at least this many readings (a slow magnetometer's window
// holds only a few, and two readings that happen to agree show no steadiness).
constexpr int kMinLearningReadings = 10;
// A magnetometer reading after a longer gap counts as this long a time of readings [s].
constexpr double kMaxMagInterval_s = 1.0;
// The rest detector's mean of the specific force follows with this time constant [s].
constexpr double kRestMeanTau_s = 0.5;
// Its mean of the rate with this one [s], the interval at which the thresholds are stated (100
// Hz, as every noise here): a reading of a faster gyro carries more noise (sqrt(10) times at
// 1 kHz) and is averaged to a 100 Hz reading's first. Longer would still say "rest" while a
// board begins to turn (the rest update then learns the turn as bias).
constexpr double kRestRateTau_s = kReferenceDt_s;
// The rest test allows this many standard deviations of the bias estimate's error (updateRest).
constexpr double kRestBiasSigmas = 3.0;
// The vibration variance is averaged over this window [s].
constexpr double kVibrationWindow_s = 1.0;
// An accelerometer with R beyond this multiple of the still sensor's is doubted
// (AccelerometerTrust::doubted_teaches_no_bias): more than half of its variance is not the
// sensor's own.
constexpr double kDoubtedInflation = 2.0;
// The magnetometer's delay estimate stays within +- this [s] (MagnetometerDelay).
constexpr double kMaxMagDelay_s = 0.1;
// Its estimator learns from readings while the board turns faster than 0.5 rad/s (30 deg/s;
// squared here): slower, a 12 ms delay turns the field by less than 0.35 deg, 0.3 uT of 50,
// under a magnetometer's noise, and the comparison's arithmetic is spared.
constexpr double kMinDelayEvidenceRate2 = 0.5 * 0.5;
// ... and solves for it on every this many of those readings.
constexpr int kMagDelaySolveInterval = 8;
// The gyro's scale correction stays within +- this (GyroScale): beyond, the gyro is not
// calibrated at all (a wrong full-scale setting), which no correction of this size mends.
constexpr double kMaxGyroScale = 0.1;
// The error of the scale's comparison per reading [uT], on which its prior's weight
// (GyroScale) rests. Not the magnetometer's noise: the field's calibration residual, which turns
// with the board as a scale error would and which a window's readings (and the next windows' of
// a slowly turning board) share. Only its ratio to the prior's spread matters; with 3 %
// cross-validated (docs/estimator.md, "The gyro's scale"). Tied to `mag_noise` instead, a user
// who gave the magnetometer's true noise (1 uT) would have weakened the prior a hundredfold.
constexpr double kGyroScaleEvidenceNoise_uT = 10.0;
// P is made exactly symmetric again every this many steps.
constexpr int kSymmetrisationInterval = 16;

// Rotation about the earth's vertical, applied on the earth side: q <- q_z(angle) (x) q.
Eigen::Matrix4d earthYawMatrix(double angle_rad) {
    return ekf::leftProductMatrix(
        Quat4(std::cos(0.5 * angle_rad), 0.0, 0.0, std::sin(0.5 * angle_rad)));
}

}  // namespace

AttitudeEkf::DerivedParameters::DerivedParameters(const AttitudeEkfConfig& c) {
    const double a = c.trust.gravity_direction_accuracy_rad,
                 m = c.trust.field_direction_accuracy_rad;
    if (a > 0.0) inverse_gravity_accuracy2 = 1.0 / (a * a);
    if (m > 0.0) inverse_field_accuracy2 = 1.0 / (m * m);
    sin_dip_tolerance = std::sin(c.robust.mag_dip_tolerance_rad);
    // A prior's weight as readings' worth of evidence, (noise / sigma)^2; a prior without spread
    // (sd 0) is a value as given, not estimated, and has none.
    const auto prior_weight = [](double noise, double sigma) {
        return sigma > 0.0 ? (noise / sigma) * (noise / sigma) : 0.0;
    };
    mag_delay_prior_weight = prior_weight(c.mag_noise_uT, c.mag_delay.prior_sigma_s);
    gyro_scale_prior_weight = prior_weight(kGyroScaleEvidenceNoise_uT, c.gyro_scale.prior_sigma);
    gyro_scale_max_vibration2 = c.gyro_scale.max_vibration_mps2 * c.gyro_scale.max_vibration_mps2;
}

AttitudeEkf::AttitudeEkf(const AttitudeEkfConfig& config)
    : config_(config), derived_(config), gate_(config.gate) {
    reset();
}

void AttitudeEkf::reset() {
    gate_.reset();
    rejections_ = {};
    state_ = {};
}

void AttitudeEkf::setConfig(const AttitudeEkfConfig& config) {
    // A newly given earth field replaces what was learned; otherwise the state keeps its own.
    if (config.mag_reference_ned_uT != config_.mag_reference_ned_uT && config.mag_reference_ned_uT)
        setReference(*config.mag_reference_ned_uT);
    config_ = config;
    derived_ = DerivedParameters(config);
    gate_ = SampleGate(config.gate);
    // A new delay prior takes effect at once, not at the next solve (which a board that has not
    // turned fast yet never reaches): the estimate is solved again from the sums with it.
    if (comparingField()) solveMagnetometerDelay();
    // The step's and the interval's constants depend on the parameters.
    state_.step.dt_s = -1.0;
    state_.mag_step.dt_s = -1.0;
    // The strapdown frame may not have followed the gyro while the estimate was off.
    state_.mag_delay.window_started = false;
}

std::optional<double> AttitudeEkf::magnetometerDelay_s() const {
    if (config_.mag_delay.estimated())
        return state_.mag_delay.information > 0.0 ? state_.mag_delay.estimate_s
                                                  : config_.mag_delay.prior_s;
    if (config_.mag_delay.prior_s != 0.0) return config_.mag_delay.prior_s;
    return std::nullopt;
}

bool AttitudeEkf::comparingField() const {
    return config_.mag_delay.estimated() || config_.gyro_scale.estimate;
}

std::optional<Vec3> AttitudeEkf::gyroScaleCorrection() const {
    if (!config_.gyro_scale.estimate) return std::nullopt;
    return state_.gyro_scale.estimate;
}

Vec3 AttitudeEkf::correctedRate(const Vec3& reading) const {
    if (!config_.gyro_scale.estimate) return reading;
    return reading + reading.cwiseProduct(state_.gyro_scale.estimate);
}

std::optional<Vec3> AttitudeEkf::magneticReference_uT() const {
    if (state_.mag_reference) return state_.mag_reference->ned_uT;
    return config_.mag_reference_ned_uT;
}

void AttitudeEkf::setReference(const Vec3& ned_uT) {
    AttitudeEkfState::ReferenceField r;
    r.ned_uT = ned_uT;
    r.norm_uT = ned_uT.norm();
    const double horizontal = ned_uT.head<2>().norm();
    if (r.norm_uT > 0.0) {
        r.dip_sin = ned_uT.z() / r.norm_uT;
        r.dip_cos = horizontal / r.norm_uT;
    }
    if (horizontal > 0.0) {
        r.heading_cos = ned_uT.x() / horizontal;
        r.heading_sin = ned_uT.y() / horizontal;
    }
    state_.mag_reference = r;
}

bool AttitudeEkf::update(const ImuSample& s) {
    const GatedSample g = gate_.check(s, rejections_);
    if (!g.accepted) return false;
    if (!state_.initialised) {
        if (g.acc_usable) {
            if (config_.mag_reference_ned_uT) setReference(*config_.mag_reference_ned_uT);
            initialise(s);
            if (g.mag_usable && !state_.mag_reference) learnReference(attitude() * s.mag_uT, 0.0);
        }
        return true;
    }
    if (g.after_gap && g.acc_usable) {
        // The board turned while no sample came: the attitude held from before the gap is
        // stale by an unknown rotation, and the gates would refuse the corrections that could
        // bring it back as outliers. Start the attitude again as at the first sample (TRIAD);
        // the gyro biases, the learned earth field and |g|, which the gap did not change, are
        // kept; the measures that followed the old attitude (the strapdown low-pass, the
        // accelerometer's innovation level, the disturbance and rest trackers) start again.
        AttitudeEkfState fresh;
        fresh.mag_reference = state_.mag_reference;
        fresh.gravity_mps2 = state_.gravity_mps2;
        fresh.mag_delay = state_.mag_delay;
        fresh.mag_delay.window_started = false;
        fresh.gyro_scale = state_.gyro_scale;
        const Vec3 bias = state_.x.tail<3>();
        state_ = fresh;
        initialise(s);
        state_.x.tail<3>() = bias;
        ++rejections_.restarts_after_gap;
        return true;
    }
    const double dt = g.dt_s;
    // The reading itself builds the scale's evidence; everything else takes the true rate.
    const Vec3 gyro = correctedRate(s.gyro_radps);
    // A last line of defence: an update that would make the state non-finite is undone (the
    // covariance restarts from its initial value; copying it every sample would cost more).
    const ekf::State x_before = state_.x;
    const bool guard = g.gyro_saturated && config_.robust.gyro_saturation_guard;
    predict(gyro, dt, guard);
    if (config_.gyro_scale.estimate) integrateStrapdownRate(s.gyro_radps, dt);
    // The strapdown frame of the accelerometer low-pass and of the magnetometer's delay followed
    // the clipped rate: restart them.
    if (guard) {
        state_.strapdown.started = false;
        state_.mag_delay.window_started = false;
    }
    AttitudeEkfState::AccelerometerWeight& w = state_.acc_weight;
    if (g.acc_saturated) {
        // What the low-pass and the vibration measure hold is clipped and rectified.
        w.clipping_holdoff_s = config_.trust.clipping_holdoff_s;
        w.history = 0;
        state_.strapdown.started = false;
    }
    if (g.acc_usable) {
        // The scale's estimate needs the measure whether or not it weighs the accelerometer.
        if (config_.trust.vibration_noise || config_.gyro_scale.estimate)
            trackVibration(s.acc_mps2);
        const Vec3 f = inertialLowpass(s.acc_mps2);
        if (w.clipping_holdoff_s > 0.0)
            w.clipping_holdoff_s -= dt;
        else
            updateAccelerometer(f, dt);
    }
    // A magnetometer slower than the IMU (a flight log's, a board's) has readings on some
    // samples only: its noise is scaled by the time since its last reading, not the IMU's step,
    // so that it corrects as much per second at any rate.
    state_.mag_interval_s += dt;
    if (g.mag_usable) {
        const double mag_dt = std::min(state_.mag_interval_s, kMaxMagInterval_s);
        state_.mag_interval_s = 0.0;
        const Vec3 m = alignMagnetometer(s.mag_uT, gyro, mag_dt);
        // The field in the earth frame by the current estimate: e = C(q) m (ekf_model.h); the
        // paper's three-axis update alone does not need it.
        const bool three_axis =
            state_.heading_set && state_.mag_reference && !config_.robust.mag_disturbance_gate &&
            !config_.robust.mag_heading_only && !config_.trust.magnetic_disturbance_noise;
        const Quat4 q = state_.x.head<4>();
        Vec3 e = three_axis ? Vec3::Zero() : ekf::bodyVector(Quat4(q(0), -q(1), -q(2), -q(3)), m);
        // Started before the first magnetometer reading: the heading comes from this one, as
        // TRIAD would have given it.
        if (!state_.heading_set) {
            alignHeading(e);
            e = attitude() * m;
        }
        if (!state_.mag_reference) {
            learnReference(e, mag_dt);
        } else if (!config_.robust.mag_disturbance_gate || !magneticallyDisturbed(e, mag_dt)) {
            if (config_.robust.mag_heading_only) {
                updateHeading(m, e, mag_dt);
            } else {
                updateMagnetometer(m, e, mag_dt);
            }
        }
        addMagnetometerDelayEvidence();
    }
    if (config_.robust.rest_bias_update) updateRest(s.acc_mps2, gyro, dt);
    symmetrise();
    // A sum is NaN or Inf if any term is (or if it overflows, which is a fault as well).
    if (!std::isfinite(state_.x.sum() + state_.p.sum())) {
        state_.x = x_before;
        resetCovariance();
        ++rejections_.numeric_faults;
    }
    state_.time_s += dt;
    return true;
}

void AttitudeEkf::initialise(const ImuSample& s) {
    Quat q = attitudeFromAcc(s.acc_mps2);
    if (s.mag_uT.norm() > config_.gate.min_vector_norm &&
        s.acc_mps2.normalized().cross(s.mag_uT.normalized()).norm() > kMinTriadSine) {
        q = attitudeFromAccMag(s.acc_mps2, s.mag_uT);
        // TRIAD puts the field's horizontal part on +X; a given reference may point elsewhere.
        if (const auto reference = magneticReference_uT()) {
            const double offset = std::atan2(reference->y(), reference->x());
            q = Quat(Eigen::AngleAxisd(offset, Vec3::UnitZ())) * q;
        }
    }
    state_.heading_set = s.mag_uT.norm() > config_.gate.min_vector_norm;
    state_.x.head<4>() = ekf::toVector(q.normalized());
    state_.x.tail<3>().setZero();
    resetCovariance();
    state_.kinetic.last_acc_mps2 = s.acc_mps2;
    state_.kinetic.lowpass_acc_mps2 = s.acc_mps2;
    state_.rest.acc_mean_mps2 = s.acc_mps2;
    state_.rest.gyro_mean_radps = correctedRate(s.gyro_radps);
    if (state_.mag_delay.information == 0.0) solveMagnetometerDelay();  // the prior itself
    state_.initialised = true;
}

void AttitudeEkf::resetCovariance() {
    // An isotropic angle variance sigma^2 is (sigma^2 / 4) (I - q q^T) in the paper's 7-state
    // form: T (sigma^2 I) T^T (attitude_ekf_state.h).
    ErrorCovariance& p = state_.p;
    p.setZero();
    p.diagonal()
        .segment<3>(kAttitudeErrorRow)
        .setConstant(config_.initial_attitude_sigma_rad * config_.initial_attitude_sigma_rad);
    p.diagonal()
        .segment<3>(kBiasErrorRow)
        .setConstant(config_.initial_bias_sigma_radps * config_.initial_bias_sigma_radps);
}

Matrix7 AttitudeEkf::covariance() const {
    Eigen::Matrix<double, 7, 8> t = Eigen::Matrix<double, 7, 8>::Zero();
    t.block<4, 3>(0, kAttitudeErrorRow) = 0.5 * ekf::tangentBasis(state_.x.head<4>());
    t.block<3, 3>(4, kBiasErrorRow).setIdentity();
    return t * state_.p * t.transpose();
}

const AttitudeEkfState::IntervalConstants& AttitudeEkf::intervalConstants(
    AttitudeEkfState::IntervalConstants& c, double dt) const {
    if (std::abs(dt - c.dt_s) <= kSameStepTolerance * dt) return c;
    c.dt_s = dt;
    c.reference_scale = kReferenceDt_s / dt;
    c.sustained_alpha = config_.trust.sustained_window_s > 0.0
                            ? std::min(1.0, dt / config_.trust.sustained_window_s)
                            : 1.0;
    return c;
}

void AttitudeEkf::updateStepConstants(double dt) {
    AttitudeEkfState::StepConstants& c = state_.step;
    if (std::abs(dt - c.dt_s) <= kSameStepTolerance * dt) return;
    intervalConstants(c, dt);
    c.bias_decay = (-config_.bias_beta_per_s * dt).array().exp().matrix();
    c.kinetic_decay = std::exp(-dt / config_.kinetic.memory_s);
    // Exact discrete Gauss-Markov variance sigma^2 (1 - exp(-2 beta dt)).
    c.bias_noise =
        config_.bias_sigma_radps.cwiseAbs2().cwiseProduct(Vec3::Ones() - c.bias_decay.cwiseAbs2());
    c.inverse_dt = 1.0 / dt;
    c.strapdown_lowpass_alpha = dt / (config_.robust.acc_inertial_lowpass_s + dt);
    c.kinetic_lowpass_alpha = dt / (config_.kinetic.lowpass_s + dt);
    c.vibration_alpha = std::min(1.0, dt / kVibrationWindow_s);
    c.rest_mean_alpha = std::min(1.0, dt / kRestMeanTau_s);
    c.rest_rate_alpha = std::min(1.0, dt / kRestRateTau_s);
}

void AttitudeEkf::predict(const Vec3& gyro, double dt, bool saturated) {
    ekf::State& x = state_.x;
    ErrorCovariance& p = state_.p;
    const Quat4 q = x.head<4>();
    const Vec3 theta = (gyro - x.tail<3>()) * dt;
    Quat4 dq;
    ekf::Matrix43 ddq;
    ekf::rotationIncrementWithJacobian(theta, dq, ddq);
    const Eigen::Matrix4d a = ekf::rightProductMatrix(dq);
    updateStepConstants(dt);
    const Vec3& d = state_.step.bias_decay;

    x.head<4>() = a * q;
    if (config_.robust.acc_inertial_lowpass_s > 0.0 || comparingField()) {
        // dq is a unit quaternion, so |q| stays 1 to rounding: one Newton step keeps it there.
        Quat4& sq = state_.strapdown.q;
        sq = a * sq;
        sq *= 0.5 * (3.0 - sq.squaredNorm());
        state_.strapdown.rotation_current = false;
    }
    x.tail<3>() = d.cwiseProduct(x.tail<3>());

    // The paper's F = [[M_R(dq), -dt M_L(q) d(dq)/d(theta)], [0, D]] (ekf_model.h) in the error
    // state (attitude_ekf_state.h): F T(q) = T(q') F_e with
    //   F_e = [[C(dq)^T, G], [0, D]],  G = -2 dt Xi(dq)^T d(dq)/d(theta),
    // since M_R(dq) Xi(q) v = q (x) [0, v] (x) dq = Xi(q') vec(dq* (x) [0, v] (x) dq) and
    // Xi(q')^T M_L(q) w = vec(dq* (x) w) (|dq| = 1, so d(dq)/d(theta) is orthogonal to dq and
    // the bias's column lies in the tangent space). G is -dt times the right Jacobian of SO(3).
    const Eigen::Matrix3d rt = ekf::fromVector(dq).toRotationMatrix().transpose();
    const Eigen::Matrix3d g = (-2.0 * dt) * (ekf::tangentBasis(dq).transpose() * ddq);
    // P <- F_e P F_e^T by whole columns (attitude_ekf_state.h's padding).
    // Z = P F_e^T: its attitude column j is sum_k rt(j, k) P.col(k) + g(j, k) P.col(4 + k).
    // Then F_e Z, symmetric: its bias rows are D Z's, its attitude block's column j is
    // rt Z_a(j) + g Z_b(j) (the attitude and bias rows of Z's column j), its bias block D P_bb D.
    constexpr int b0 = kBiasErrorRow;
    ErrorVector z[3];
    for (int j = 0; j < 3; ++j) {
        z[j] = rt(j, 0) * p.col(0) + rt(j, 1) * p.col(1) + rt(j, 2) * p.col(2) +
               g(j, 0) * p.col(b0) + g(j, 1) * p.col(b0 + 1) + g(j, 2) * p.col(b0 + 2);
    }
    const Eigen::Vector4d d4(d.x(), d.y(), d.z(), 0.0);
    p.bottomRightCorner<4, 4>() = p.bottomRightCorner<4, 4>().cwiseProduct(d4 * d4.transpose());
    for (int j = 0; j < 3; ++j) {
        const Vec3 za = z[j].head<3>(), zb = z[j].segment<3>(b0);
        p.col(j).head<3>() = rt * za + g * zb;
        p.col(j).tail<4>() = d4.cwiseProduct(z[j].tail<4>());
    }
    p.topRightCorner<4, 4>() = p.bottomLeftCorner<4, 4>().transpose();

    // Q: the rate's white noise enters the attitude as an angle variance N^2 dt per axis (the
    // 7-state form's (N^2 dt / 4)(I - q' q'^T)), the bias noise through G = [0; I]
    // (updateStepConstants()). The angle random walk, with the rate-proportional part
    // (scale-factor errors).
    const double n = config_.gyro_noise_density_radps_sqrthz;
    const double kappa = config_.gyro_rate_noise_per_sqrthz;
    double angle_variance = n * n * dt;
    if (kappa > 0.0) angle_variance += kappa * kappa * theta.squaredNorm() * state_.step.inverse_dt;
    if (saturated) {
        angle_variance += config_.robust.saturation_attitude_noise_rad *
                          config_.robust.saturation_attitude_noise_rad;
    }
    p.diagonal().segment<3>(kAttitudeErrorRow).array() += angle_variance;
    p.diagonal().segment<3>(kBiasErrorRow) += state_.step.bias_noise;
}

const Eigen::Matrix3d& AttitudeEkf::strapdownRotation() {
    AttitudeEkfState::Strapdown& sd = state_.strapdown;
    if (!sd.rotation_current) {
        sd.rotation = ekf::fromVector(sd.q).toRotationMatrix();
        sd.rotation_current = true;
    }
    return sd.rotation;
}

Vec3 AttitudeEkf::inertialLowpass(const Vec3& f) {
    const double tau = config_.robust.acc_inertial_lowpass_s;
    if (!(tau > 0.0)) return f;
    AttitudeEkfState::Strapdown& sd = state_.strapdown;
    // The rotation body -> strapdown frame as a matrix, once, for both directions.
    const Eigen::Matrix3d& r = strapdownRotation();
    const Vec3 f_inertial = r * f;
    if (!sd.started) {
        sd.samples = 0;
        sd.started = true;
    }
    // After a (re)start the mean of all samples so far, until the exponential window holds as
    // many: a restart from one sample would give that one sample most of the weight for a
    // whole time constant.
    ++sd.samples;
    const double window_alpha = state_.step.strapdown_lowpass_alpha;  // dt / (tau + dt)
    const auto samples = static_cast<double>(sd.samples);
    const double alpha = window_alpha * samples < 1.0 ? 1.0 / samples : window_alpha;
    sd.acc_mps2 += alpha * (f_inertial - sd.acc_mps2);
    return r.transpose() * sd.acc_mps2;
}

Vec3 AttitudeEkf::alignMagnetometer(const Vec3& m, const Vec3& gyro, double interval) {
    AttitudeEkfState::MagnetometerDelay& d = state_.mag_delay;
    const MagnetometerDelay& cfg = config_.mag_delay;
    const Vec3 rate = gyro - state_.x.tail<3>();
    // Turning slower, the delay hardly shows and matters as little: the window starts again at
    // the next reading that turns fast enough.
    const bool compare = comparingField();
    if (compare && rate.squaredNorm() < kMinDelayEvidenceRate2) {
        d.window_started = false;
    } else if (compare) {
        const Eigen::Matrix3d& r = strapdownRotation();
        d.pending_field_uT = r * m;
        d.pending_rate_radps = r * rate;
        d.pending_interval_s = interval;
        d.pending = true;
    }
    const double delay = cfg.estimated() ? d.estimate_s : cfg.prior_s;
    return m - delay * rate.cross(m);
}

void AttitudeEkf::addMagnetometerDelayEvidence() {
    AttitudeEkfState::MagnetometerDelay& d = state_.mag_delay;
    if (!d.pending) return;
    d.pending = false;
    // A field the disturbance gate refused (robust) is no evidence of its timing, neither in
    // the sums nor in the window's means. The gate has judged this reading by now (before, the
    // sums read its verdict on the reading before).
    if (state_.disturbance.disturbed) return;
    const Vec3& f = d.pending_field_uT;
    const Vec3& w = d.pending_rate_radps;
    AttitudeEkfState::GyroScale& gs = state_.gyro_scale;
    if (!d.window_started) {
        d.mean_field_uT = f;
        d.mean_rate_radps = w;
        gs.turn_from_mean.setZero();
        d.window_started = true;
        return;
    }
    const Vec3 x = (w - d.mean_rate_radps).cross(f);
    Vec3 nu = f - d.mean_field_uT;
    const double alpha = std::min(1.0, d.pending_interval_s / config_.mag_delay.window_s);
    if (config_.gyro_scale.estimate) {
        // While the board vibrates or is knocked, the gyro follows a fast turn that the
        // magnetometer's own filter passes at less than its full gain: no evidence of the scale.
        // The vibration is an average over kVibrationWindow_s: until it has had that long (after
        // the start, a restart after a gap), it reads low and says nothing.
        const bool steady =
            state_.time_s >= kVibrationWindow_s &&
            state_.acc_weight.vibration_variance_mps2 < derived_.gyro_scale_max_vibration2;
        // The readings of a window share their errors (GyroScale): every 8th of them carries
        // nearly all its evidence, at an eighth of the arithmetic.
        const Eigen::Matrix3d& k = gs.turn_from_mean;
        if (steady && (d.readings + 1) % kMagDelaySolveInterval == 0) {
            ++gs.readings;
            Eigen::Matrix3d xs;  // X = [F_S]x (K - K_bar), column by column
            for (int j = 0; j < 3; ++j) xs.col(j) = d.mean_field_uT.cross(k.col(j));
            nu += xs * gs.estimate;
            gs.information.noalias() += xs.transpose() * xs;
            gs.delay_cross.noalias() += xs.transpose() * x;
            gs.correlation.noalias() += xs.transpose() * nu;
        }
        gs.turn_from_mean *= 1.0 - alpha;  // K_bar += alpha (K - K_bar)
        if (steady) gs.windows += alpha;
    }
    d.information += x.squaredNorm();
    d.correlation += x.dot(nu);
    // The delay (and the scale) are the board's, constant: solved for on every few readings
    // only (a division's latency on every reading costs 2 % of the filter's time).
    if (++d.readings % kMagDelaySolveInterval == 0) solveMagnetometerDelay();
    d.mean_field_uT += alpha * (f - d.mean_field_uT);
    d.mean_rate_radps += alpha * (w - d.mean_rate_radps);
}

void AttitudeEkf::integrateStrapdownRate(const Vec3& gyro_reading, double dt) {
    if (!state_.mag_delay.window_started) return;
    // K += R_S diag(omega_reading) dt (GyroScale): column j is R_S's scaled by omega_j dt.
    const Vec3 theta = gyro_reading * dt;
    state_.gyro_scale.turn_from_mean.noalias() += strapdownRotation() * theta.asDiagonal();
}

void AttitudeEkf::solveMagnetometerDelay() {
    if (config_.gyro_scale.estimate) {
        solveDelayAndGyroScale();
        return;
    }
    AttitudeEkfState::MagnetometerDelay& d = state_.mag_delay;
    const double prior = config_.mag_delay.prior_s;
    if (d.information == 0.0) {
        d.estimate_s = prior;  // no evidence: the prior itself (as magnetometerDelay_s() says)
        return;
    }
    // Least squares with the prior as w0 readings' worth of evidence (MagnetometerDelay).
    const double w0 = derived_.mag_delay_prior_weight;
    d.estimate_s = std::clamp((d.correlation + w0 * prior) / (d.information + w0), -kMaxMagDelay_s,
                              kMaxMagDelay_s);
}

void AttitudeEkf::solveDelayAndGyroScale() {
    AttitudeEkfState::MagnetometerDelay& d = state_.mag_delay;
    AttitudeEkfState::GyroScale& gs = state_.gyro_scale;
    const double prior = config_.mag_delay.prior_s;
    // Least squares for theta = [delta, s] with the priors as evidence (GyroScale):
    // (N + W) theta = c + W theta_prior, s's prior 0, counted once per window of readings.
    // Two approximations, both exact once the estimate has settled: the delay's sums hold every
    // reading and the scale's every 8th (on the others what is left of the scale error is noise
    // to the delay), and nu + X s_hat takes the drift as made by today's s_hat, which moved
    // during the window.
    Eigen::Matrix3d scale_normal = gs.information;
    const double readings_per_window =
        gs.windows > 0.0 ? std::max(1.0, static_cast<double>(gs.readings) / gs.windows) : 1.0;
    scale_normal.diagonal().array() += derived_.gyro_scale_prior_weight * readings_per_window;
    Vec3 scale;
    if (config_.mag_delay.estimated()) {
        const double w0 = derived_.mag_delay_prior_weight;
        Eigen::Matrix4d normal;
        normal(0, 0) = d.information + w0;
        normal.block<3, 1>(1, 0) = gs.delay_cross;
        normal.block<1, 3>(0, 1) = gs.delay_cross.transpose();
        normal.bottomRightCorner<3, 3>() = scale_normal;
        Eigen::Vector4d right;
        right(0) = d.correlation + w0 * prior;
        right.tail<3>() = gs.correlation;
        const Eigen::LLT<Eigen::Matrix4d> llt(normal);
        const Eigen::Vector4d theta = llt.solve(right);
        // A system that is not positive definite (a prior of no spread given through the API)
        // leaves both estimates where they were: a NaN here would reach every rate.
        if (llt.info() != Eigen::Success || !theta.allFinite()) return;
        d.estimate_s = std::clamp(theta(0), -kMaxMagDelay_s, kMaxMagDelay_s);
        scale = theta.tail<3>();
    } else {
        // The delay as given: what it explains is taken off before the scale's solve.
        const Eigen::LLT<Eigen::Matrix3d> llt(scale_normal);
        scale = llt.solve(gs.correlation - prior * gs.delay_cross);
        if (llt.info() != Eigen::Success || !scale.allFinite()) return;
        d.estimate_s = prior;
    }
    gs.estimate = scale.cwiseMax(-kMaxGyroScale).cwiseMin(kMaxGyroScale);
}

void AttitudeEkf::updateAccelerometer(const Vec3& f, double dt) {
    AttitudeEkfState::Kinetic& kin = state_.kinetic;
    const double g = state_.gravity_mps2;
    kin.last_acc_mps2 = f;
    if (config_.kinetic.enabled) {
        const Vec3 previous_lowpass = kin.lowpass_acc_mps2;
        kin.lowpass_acc_mps2 += state_.step.kinetic_lowpass_alpha * (f - kin.lowpass_acc_mps2);
        const double decay = state_.step.kinetic_decay;
        kin.norm_peak_mps2 =
            std::max(std::abs(kin.lowpass_acc_mps2.norm() - g), kin.norm_peak_mps2 * decay);
        if (config_.kinetic.jerk_gain_s > 0.0) {
            kin.jerk_peak_mps3 = std::max((kin.lowpass_acc_mps2 - previous_lowpass).norm() / dt,
                                          kin.jerk_peak_mps3 * decay);
        }
    }
    if (config_.robust.acc_gate && std::abs(f.norm() - g) > config_.robust.acc_gate_mps2) return;

    double sigma2 = config_.acc_noise_mps2 * config_.acc_noise_mps2;
    if (config_.kinetic.enabled) {
        const double en = config_.kinetic.norm_gain * kin.norm_peak_mps2;
        const double ej = config_.kinetic.jerk_gain_s * kin.jerk_peak_mps3;
        sigma2 += en * en + ej * ej;
    }
    const AttitudeEkfState::StepConstants& step = state_.step;
    double r = sigma2 * step.reference_scale;
    if (config_.trust.vibration_noise) r += state_.acc_weight.vibration_variance_mps2;
    const double still = config_.acc_noise_mps2 * config_.acc_noise_mps2 * step.reference_scale;
    updateBodyVector(BodyVectorSensor::Accelerometer, f, Vec3(0.0, 0.0, -g), r,
                     config_.robust.acc_tilt_only, still, step);
}

void AttitudeEkf::trackVibration(const Vec3& f) {
    AttitudeEkfState::AccelerometerWeight& w = state_.acc_weight;
    if (w.history == 2) {
        const Vec3 second_difference = f - 2.0 * w.previous_mps2 + w.before_previous_mps2;
        // Per axis: |d|^2 / 3 is 6 sigma^2 for white noise.
        const double sample = second_difference.squaredNorm() * (1.0 / 18.0);
        w.vibration_variance_mps2 +=
            state_.step.vibration_alpha * (sample - w.vibration_variance_mps2);
    } else {
        ++w.history;
    }
    w.before_previous_mps2 = w.previous_mps2;
    w.previous_mps2 = f;
}

double AttitudeEkf::sustainedGrowth(double& level_rad2, double innovation_rad2,
                                    double own_variance_rad2, double inverse_accuracy2,
                                    double alpha, double max_growth) {
    level_rad2 += alpha * (innovation_rad2 - level_rad2);
    const double excess = std::max(0.0, level_rad2 - own_variance_rad2);
    const double grow = std::min(max_growth, 1.0 + excess * inverse_accuracy2);
    return grow * grow;
}

void AttitudeEkf::updateBodyVector(BodyVectorSensor sensor, const Vec3& z, const Vec3& v_earth,
                                   double r, bool tilt_only, double still_r,
                                   const AttitudeEkfState::IntervalConstants& interval) {
    const Quat4 q = state_.x.head<4>();
    const Vec3 predicted = ekf::bodyVector(q, v_earth);
    // The measurement is processed in the basis (u1, u2, p) with p along the prediction; R is
    // isotropic (r I), so the rotated noise is still r I. A rotation delta_theta of the body
    // frame turns the prediction to p + p x delta_theta, so a row u^T (z - h) has the error
    // state's row ((u x p)^T, 0) (the paper's H = dh/dq through T, attitude_ekf_state.h), and
    // the row along p is zero: a rotation cannot change |h|. u1, u2 are orthogonal to p but not
    // normalised (no square root on the hot path): a row u^T (z - h) has variance |u|^2 r.
    const Vec3& p = predicted;
    const double np = p.squaredNorm();
    // The helper axis must not be near p, or u1 = axis x p is short and inaccurate (compared
    // squared: no square root on the hot path).
    constexpr double kMaxHelperAxisShare = 0.9;
    const Vec3 axis = p.x() * p.x() < kMaxHelperAxisShare * kMaxHelperAxisShare * np
                          ? Vec3::UnitX()
                          : Vec3::UnitY();
    const Vec3 u1 = axis.cross(p);
    const Vec3 u2 = p.cross(u1);
    const Vec3 innovation = z - predicted;
    // u1 x p, and u2 x p = (p x u1) x p = |p|^2 u1 (u1 is orthogonal to p).
    // Padded to 4 rows as P is (attitude_ekf_state.h).
    Eigen::Matrix<double, 4, 2> ht;
    ht.col(0) << u1.cross(p), 0.0;
    ht.col(1) << np * u1, 0.0;
    const Eigen::Matrix<double, 8, 2> a = state_.p.leftCols<4>() * ht;
    const Eigen::Vector2d nu(u1.dot(innovation), u2.dot(innovation));
    const double n1 = u1.squaredNorm(), n2 = u2.squaredNorm();
    Eigen::Matrix2d s = ht.transpose() * a.topRows<4>();
    const AccelerometerTrust& trust = config_.trust;
    // The innovation's angle and the filter's own variance of the predicted direction, from the
    // two rows: a row u^T (z - h) is |u| |p| times an angle.
    const double inverse = 1.0 / (n1 * n2 * np);  // one division for both weights
    const double w1 = n2 * inverse, w2 = n1 * inverse;
    const double innovation_rad2 = nu(0) * nu(0) * w1 + nu(1) * nu(1) * w2;
    const auto own_variance_rad2 = [&] { return s(0, 0) * w1 + s(1, 1) * w2; };
    if (sensor == BodyVectorSensor::Accelerometer) {
        AttitudeEkfState::AccelerometerWeight& w = state_.acc_weight;
        w.last_innovation_rad = std::sqrt(innovation_rad2);
        if (trust.sustained_window_s > 0.0) {
            r *= sustainedGrowth(w.innovation_level_rad2, innovation_rad2, own_variance_rad2(),
                                 derived_.inverse_gravity_accuracy2, interval.sustained_alpha,
                                 trust.max_sustained_inflation);
        }
        w.noise_inflation = r / still_r;
        w.doubted = trust.doubted_teaches_no_bias && w.noise_inflation > kDoubtedInflation;
    } else if (trust.sustained_window_s > 0.0 && trust.field_direction_accuracy_rad > 0.0) {
        r *= sustainedGrowth(state_.field_weight.innovation_level_rad2, innovation_rad2,
                             own_variance_rad2(), derived_.inverse_field_accuracy2,
                             interval.sustained_alpha, trust.max_sustained_inflation);
    }
    // A doubted reading teaches no gyro bias.
    const bool learn_bias = !(trust.doubted_teaches_no_bias && r > kDoubtedInflation * still_r);
    s(0, 0) += r * n1;
    s(1, 1) += r * n2;
    ekf::batchUpdate<2>(state_.x, state_.p, a, s, nu,
                        tilt_only ? ekf::GainShape::TiltOnly : ekf::GainShape::Full, learn_bias);
}

void AttitudeEkf::updateMagnetometer(const Vec3& m, const Vec3& e, double dt) {
    // A disturbed field as measurement noise (the paper's idea for kinetic acceleration, on the
    // magnetometer): its norm's and dip's departures from the reference's, which no rotation
    // explains, add to R; a field whose R is more than twice the still sensor's teaches no
    // gyro bias.
    const AttitudeEkfState::IntervalConstants& interval = intervalConstants(state_.mag_step, dt);
    const double still = config_.mag_noise_uT * config_.mag_noise_uT * interval.reference_scale;
    double r = still;
    if (config_.trust.magnetic_disturbance_noise) {
        const AttitudeEkfState::ReferenceField& ref = *state_.mag_reference;
        // |e| = |m| (a rotation keeps the norm): the norm and its inverse come from the reading
        // alone and do not wait for the attitude the accelerometer's update has just moved (a
        // square root and a division off the step's chain of dependent operations); only
        // e_z and |e_h| = sqrt(|m|^2 - e_z^2) do.
        const double norm2 = m.squaredNorm();
        const double norm = std::sqrt(norm2);
        const double inverse_norm2 = norm2 > 0.0 ? 1.0 / norm2 : 0.0;
        const double horizontal = std::sqrt(std::max(0.0, norm2 - e.z() * e.z()));
        const double dip_sin_difference_norm = e.z() * ref.dip_cos - horizontal * ref.dip_sin;
        const double norm_difference = norm - ref.norm_uT;
        // (|m_r| sin(dip - dip_r))^2, sin(dip - dip_r) = (e_z cos dip_r - |e_h| sin dip_r) / |e|.
        r += norm_difference * norm_difference + ref.norm_uT * ref.norm_uT *
                                                     dip_sin_difference_norm *
                                                     dip_sin_difference_norm * inverse_norm2;
    }
    updateBodyVector(BodyVectorSensor::Magnetometer, m, state_.mag_reference->ned_uT, r, false,
                     still, interval);
}

void AttitudeEkf::updateHeading(const Vec3& m, const Vec3& e, double dt) {
    const double horizontal2 = e.x() * e.x() + e.y() * e.y();
    if (horizontal2 < kMinHorizontalFieldShare * kMinHorizontalFieldShare * e.squaredNorm()) return;
    // The heading of e against the reference's: psi = atan2(e_h x r_h, e_h . r_h), r_h unit.
    const AttitudeEkfState::ReferenceField& ref = *state_.mag_reference;
    const double psi = fastAtan2(e.y() * ref.heading_cos - e.x() * ref.heading_sin,
                                 e.x() * ref.heading_cos + e.y() * ref.heading_sin);
    const double r = config_.robust.heading_noise_rad * config_.robust.heading_noise_rad *
                     intervalConstants(state_.mag_step, dt).reference_scale;
    // The heading's row dpsi/dq in the error state: 1/2 Xi(q)^T (dpsi/dq)^T (psi does not change
    // with |q|, so dpsi/dq lies in the tangent space; attitude_ekf_state.h).
    const Quat4 q = state_.x.head<4>();
    Eigen::Vector4d h;
    h << 0.5 * (ekf::tangentBasis(q).transpose() * ekf::fieldHeadingJacobian(q, m, e).transpose()),
        0.0;
    const Eigen::Matrix<double, 8, 1> a = state_.p.leftCols<4>() * h;
    const Eigen::Matrix<double, 1, 1> s(h.dot(a.head<4>()) + r), nu(-psi);
    ekf::batchUpdate<1>(state_.x, state_.p, a, s, nu, ekf::GainShape::HeadingOnly, true);
}

void AttitudeEkf::learnReference(const Vec3& e, double dt) {
    AttitudeEkfState::FieldLearning& l = state_.learning;
    l.field_sum_uT += e;
    l.field_square_sum_uT2 += e.squaredNorm();
    l.acc_norm_sum_mps2 += state_.kinetic.last_acc_mps2.norm();
    l.time_s += dt;
    ++l.count;
    if (l.time_s < config_.learn_duration_s) return;

    if (l.count < kMinLearningReadings) return;
    const Vec3 mean = l.field_sum_uT / l.count;
    // With the disturbance gate, the earth field is learned only from a field that was steady
    // (in the earth frame) over the whole window; otherwise learning starts again. A board
    // whose motors disturb the magnetometer from the start never gets a reference and keeps
    // the heading its first sample gave.
    if (config_.robust.mag_disturbance_gate) {
        const double spread2 = l.field_square_sum_uT2 / l.count - mean.squaredNorm();
        const double limit = kSteadyShareOfNormTolerance * config_.robust.mag_norm_tolerance;
        if (spread2 > limit * limit * mean.squaredNorm()) {
            l = {};
            return;
        }
    }
    // The field's horizontal direction defines magnetic north: turn the estimate so that it
    // lies on +X and the reference has the paper's form (m_n, 0, m_d).
    turnAboutVertical(-std::atan2(mean.y(), mean.x()));
    setReference(Vec3(mean.head<2>().norm(), 0.0, mean.z()));

    // The local |g| seen by this accelerometer (scale errors included).
    const double g = l.acc_norm_sum_mps2 / l.count;
    state_.gravity_mps2 = std::clamp(g, (1.0 - kGravityLearningMargin) * kStandardGravity_mps2,
                                     (1.0 + kGravityLearningMargin) * kStandardGravity_mps2);
}

void AttitudeEkf::turnAboutVertical(double angle_rad) {
    // The error state is the body frame's and does not change: q_z (x) q (x) [1, delta_theta / 2]
    // is the turned estimate's own error.
    state_.x.head<4>() = earthYawMatrix(angle_rad) * state_.x.head<4>();
}

void AttitudeEkf::alignHeading(const Vec3& e) {
    state_.heading_set = true;
    if (e.head<2>().norm() < kMinHorizontalFieldShare * e.norm()) return;
    double reference_heading = 0.0;
    if (state_.mag_reference)
        reference_heading =
            std::atan2(state_.mag_reference->heading_sin, state_.mag_reference->heading_cos);
    turnAboutVertical(reference_heading - std::atan2(e.y(), e.x()));
}

bool AttitudeEkf::magneticallyDisturbed(const Vec3& e, double dt) {
    const RobustExtensions& cfg = config_.robust;
    AttitudeEkfState::Disturbance& d = state_.disturbance;
    const AttitudeEkfState::ReferenceField& ref = *state_.mag_reference;
    // Norm: | |e| / |m_r| - 1 | > tolerance. Dip: |dip - dip_r| > tolerance, from
    // sin(dip - dip_r) = (e_z cos dip_r - |e_h| sin dip_r) / |e| and the cosine's sign (no
    // arc tangent on the path of every reading).
    // Both multiplied by |e| (> 0: the sample gate refuses a zero field), so no division either.
    const double norm = e.norm(), horizontal = e.head<2>().norm();
    const double sin_difference_norm = e.z() * ref.dip_cos - horizontal * ref.dip_sin;
    const double cos_difference_norm = horizontal * ref.dip_cos + e.z() * ref.dip_sin;
    const bool disturbed = std::abs(norm - ref.norm_uT) > cfg.mag_norm_tolerance * ref.norm_uT ||
                           cos_difference_norm < 0.0 ||
                           std::abs(sin_difference_norm) > derived_.sin_dip_tolerance * norm;
    d.disturbed = disturbed;
    if (!disturbed) {
        d.time_s = 0.0;
        d.undisturbed_s += dt;
        // A field that only now passes the gate may be a disturbance passing through the
        // reference's values: it is used once it has passed for a while.
        return d.undisturbed_s < cfg.mag_min_undisturbed_s;
    }
    ++rejections_.mag_disturbed;
    d.undisturbed_s = 0.0;
    // Track the disturbed field in the earth frame; if it stays steady there (its vector within
    // half the norm tolerance of its own mean: an earth-fixed field, not one that turns with the
    // board) long enough, it is the new normal and becomes the reference.
    if (d.time_s == 0.0) {
        d.mean_uT = e;
        d.variance_uT2 = 0.0;
    }
    d.time_s += dt;
    const double alpha = std::min(1.0, dt / kDisturbanceTrackingTau_s);
    const Vec3 de = e - d.mean_uT;
    d.mean_uT += alpha * de;
    d.variance_uT2 = (1.0 - alpha) * (d.variance_uT2 + alpha * de.squaredNorm());
    const double limit = kSteadyShareOfNormTolerance * cfg.mag_norm_tolerance * d.mean_uT.norm();
    if (d.variance_uT2 > limit * limit) {
        d.time_s = dt;
    } else if (d.time_s >= cfg.mag_new_reference_after_s) {
        setReference(d.mean_uT);
        d.time_s = 0.0;
        d.disturbed = false;
    }
    return true;
}

void AttitudeEkf::updateRest(const Vec3& acc, const Vec3& gyro, double dt) {
    const RobustExtensions& cfg = config_.robust;
    AttitudeEkfState::Rest& rest = state_.rest;
    rest.acc_mean_mps2 += state_.step.rest_mean_alpha * (acc - rest.acc_mean_mps2);
    rest.gyro_mean_radps += state_.step.rest_rate_alpha * (gyro - rest.gyro_mean_radps);
    // Compared squared where a square root is not needed.
    // The rate is compared with the bias estimate, and a bias not yet learned is no motion:
    // the threshold widens by what the estimate's own uncertainty allows (kRestBiasSigmas sigma
    // of |b - b_hat|, sigma^2 = trace P_bb). Without it a board whose turn-on bias exceeds the
    // threshold was never at rest, so never learned the bias that rest is there to teach.
    const double gyro2 = cfg.rest_gyro_threshold_radps * cfg.rest_gyro_threshold_radps +
                         kRestBiasSigmas * kRestBiasSigmas *
                             state_.p.block<3, 3>(kBiasErrorRow, kBiasErrorRow).trace();
    const double acc2 = cfg.rest_acc_threshold_mps2 * cfg.rest_acc_threshold_mps2;
    const bool still = (rest.gyro_mean_radps - state_.x.tail<3>()).squaredNorm() < gyro2 &&
                       (acc - rest.acc_mean_mps2).squaredNorm() < acc2 &&
                       std::abs(acc.norm() - state_.gravity_mps2) < cfg.rest_acc_threshold_mps2;
    rest.duration_s = still ? rest.duration_s + dt : 0.0;
    if (!atRest()) return;
    // The gyro reading measures the bias: H = [0, I], three rows at once.
    const Eigen::Matrix<double, 8, 3> a = state_.p.middleCols<3>(kBiasErrorRow);
    const Eigen::Matrix3d gram = state_.p.block<3, 3>(kBiasErrorRow, kBiasErrorRow) +
                                 cfg.rest_bias_noise_radps * cfg.rest_bias_noise_radps *
                                     state_.step.reference_scale * Eigen::Matrix3d::Identity();
    const Vec3 nu = gyro - state_.x.tail<3>();
    ekf::batchUpdate<3>(state_.x, state_.p, a, gram, nu, ekf::GainShape::Full, true);
}

void AttitudeEkf::symmetrise() {
    // The updates keep P symmetric only up to rounding, which accumulates slowly.
    if (++state_.steps_since_symmetrisation < kSymmetrisationInterval) return;
    state_.steps_since_symmetrisation = 0;
    ErrorCovariance& p = state_.p;
    p = (0.5 * (p + p.transpose())).eval();
}

}  // namespace imuwb
