// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// The attitude EKF of Ye, Du, Wang (2012) ("paper"), its fixed-noise comparison case
// ("paper-naive") and the extended "robust" variant, as one class with switchable parts.
// Models and Jacobians: ekf_model.h. Frames: frames.h.
//
// Noise parameters are given at the reference rate of 100 Hz and scaled with the actual step so
// that the filter behaves the same at any rate: a per-sample measurement variance sigma^2 at
// 100 Hz becomes sigma^2 * (0.01 s / dt).
//
// Kinetic acceleration as measurement noise (paper, section "measurement noise"): the
// accelerometer's per-axis variance is
//   R_acc = sigma_acc^2 + (lambda * e_norm)^2 + (mu * e_jerk)^2
//   e_norm = peak-hold of | |f| - g | with exponential decay, time constant tau
//   e_jerk = peak-hold of |f_k - f_{k-1}| / dt, same decay
// (f low-passed first, time constant kinetic.lowpass_s)
// so that R stays large during the whole of an acceleration manoeuvre, not just at its peaks
// (| |f| - g | is second order in the kinetic acceleration and passes through zero twice per
// push).
//
// The defaults written here are the paper's filter ("paper"); filter_factory.cpp derives
// "paper-naive" and "robust" from them, changing only what differs.

#include <optional>
#include <string>

#include "imuwb/attitude_ekf_state.h"
#include "imuwb/attitude_filter.h"
#include "imuwb/ekf_model.h"
#include "imuwb/sample_gate.h"

namespace imuwb {

struct KineticAccelerationNoise {
    bool enabled = true;       // false: fixed R (the paper's naive comparison case)
    double norm_gain = 10.0;   // lambda [-]: std per m/s^2 of | |f| - g |
    double jerk_gain_s = 0.0;  // mu [s]: std per m/s^3 of |df/dt| (off by default)
    double memory_s = 1.0;     // tau [s]: decay of the peak holds
    // e_norm and e_jerk are taken from the accelerometer low-passed with this time constant,
    // so that zero-mean vibration does not count as kinetic acceleration.
    double lowpass_s = 0.1;
};

// When the accelerometer cannot be measuring gravity (docs/estimator.md, "Accelerometer
// trust"), for the paper's filter and the robust one alike: R grows with what is measured, and
// an accelerometer that is doubted teaches no gyro bias. The kinetic-acceleration noise above
// is the paper's own part of this; these are what a vibrating, clipping multirotor adds.
struct AccelerometerTrust {
    // Vibration is measurement noise: its variance per axis, from the specific force's second
    // differences (which a hand's or a vehicle's own motion hardly reaches: var(f_k - 2 f_{k-1} +
    // f_{k-2}) = 6 sigma^2 for white noise), averaged over a second, is added to R per sample.
    bool vibration_noise = true;
    // A disturbed magnetic field is measurement noise too: the departures of its norm and dip
    // from the reference's, which no rotation explains, add to the three-axis update's R.
    bool magnetic_disturbance_noise = true;
    // After a sample at the accelerometer's range, what follows carries the clipped and rectified
    // force: the accelerometer is not used for this long [s] and its low-pass restarts.
    double clipping_holdoff_s = 1.0;
    // Sustained kinetic acceleration: the mean square of the accelerometer's innovation angle
    // over this window [s] beyond the filter's own tilt variance, `excess`, multiplies R by
    // min(max_sustained_inflation, 1 + excess / accuracy^2)^2, accuracy being how well the
    // averaged force gives gravity's direction while the board does not accelerate for long.
    // 0 = off.
    double sustained_window_s = 3.0;
    double gravity_direction_accuracy_rad = 0.035;  // 2 deg
    // The same for the three-axis magnetometer update, over the same window: a field that stays
    // off the predicted direction for seconds (motor currents, iron nearby, a residual of
    // calibration the norm and dip do not show) multiplies its R by
    // min(max_sustained_inflation, 1 + excess / accuracy^2)^2, accuracy being how well a
    // calibrated field gives its direction (1 uT in 50: about 1 deg). 0 = off.
    double field_direction_accuracy_rad = 0.017;
    // The bound of both levels' factor on the sensor's standard deviation [-] (on top of the
    // vibration, kinetic and disturbance terms). Unbounded, a tilt error that the filter did not
    // expect (a gyro bias it has not learned) is itself a sustained innovation: R grows with it,
    // the doubted accelerometer teaches no bias, and the error grows on (docs/estimator.md, "The
    // accelerometer's doubt is bounded").
    double max_sustained_inflation = 10.0;
    // An accelerometer whose R is more than twice the still sensor's is doubted: its update
    // teaches no gyro bias (a sustained acceleration looks like a tilt drift).
    bool doubted_teaches_no_bias = true;
};

// Extensions of the robust filter. Each is switchable; docs/estimator.md gives the reason and
// the measured effect of each.
struct RobustExtensions {
    // Magnetometer corrects heading only: a scalar heading measurement whose gain is projected
    // onto rotations about the earth's vertical, so a disturbed field cannot tilt the estimate.
    bool mag_heading_only = false;
    double heading_noise_rad = 0.2;  // std at 100 Hz
    // Magnetic disturbance gating against the learned reference field.
    bool mag_disturbance_gate = false;
    double mag_norm_tolerance = 0.10;      // |m|/|m_r| - 1 beyond this: gated
    double mag_dip_tolerance_rad = 0.087;  // |dip - dip_r| beyond this (5 deg): gated
    // A disturbance that stays steady this long becomes the new reference (an iron part mounted
    // near the sensor changes the field for good).
    double mag_new_reference_after_s = 20.0;
    // After a disturbance the field must pass the gate this long before it is used again [s]
    // (a disturbance passing through the reference's values is not the reference; VQF,
    // Laidig & Seel 2023, waits 0.5 s).
    double mag_min_undisturbed_s = 0.0;
    // Rest detection: gyro and accelerometer steady for rest_time_s -> the gyro reading is
    // a direct measurement of the bias. The gyro's threshold applies to its mean over 10 ms (a
    // 100 Hz reading), not to single readings of a faster gyro, whose noise grows with the square
    // root of the sample rate.
    bool rest_bias_update = false;
    double rest_gyro_threshold_radps = 0.035;  // 2 deg/s from the bias-corrected rate
    double rest_acc_threshold_mps2 = 0.5;      // | |f| - g | and |f - mean f|
    double rest_time_s = 1.5;
    double rest_bias_noise_radps = 0.01;  // std of one gyro reading as a bias measurement
    // Gyro saturation guard: while an axis is at its range the integrated rotation is wrong,
    // so the attitude covariance is inflated and the accelerometer is trusted again.
    bool gyro_saturation_guard = false;
    double saturation_attitude_noise_rad = 0.1;  // added per saturated sample
    // Accelerometer gating: beyond this | |f| - g | the accelerometer update is skipped.
    bool acc_gate = false;
    double acc_gate_mps2 = 3.0;
    // Accelerometer corrects tilt only: the gain is projected away from rotations about the
    // earth's vertical, so kinetic acceleration cannot leak into the heading through the
    // covariance's tilt-heading correlations.
    bool acc_tilt_only = false;
    // Accelerometer low-passed in a strapdown-integrated (quasi-inertial) frame before it is used
    // as the gravity measurement, the idea of VQF (Laidig & Seel 2023): kinetic acceleration is
    // mostly zero-mean over a fraction of a second, and filtering in a frame that follows the
    // gyro removes it without the lag a body-frame filter has under rotation. 0 = off.
    double acc_inertial_lowpass_s = 0.0;
};

// The magnetometer's reading lags the gyro's (docs/estimator.md, "The magnetometer's timing"):
// its own slower sampling and filters, a value held or interpolated on a faster stream. A field
// read delta late has turned by omega x m delta since (BROAD's, 12 ms late at 700 deg/s: 8 deg),
// which a filter takes for a heading error. The reading is turned back to the gyro's time,
// m <- m - delta (omega x m) (first order in delta |omega|: 1 % at 0.15 rad), with delta
// estimated from the session's own readings:
//   in the strapdown frame S, which follows the gyro, a field read delta late is
//   f_S = m_S + delta omega_S x m_S; its exponential mean over the window, F_S, is
//   m_S + delta Omega_S x m_S, Omega_S the same mean of omega_S. So nu = f_S - F_S =
//   delta x + noise with x = (omega_S - Omega_S) x f_S, and with the prior
//   delta = (sum x.nu + w0 prior_s) / (sum |x|^2 + w0),  w0 = (mag_noise / prior_sigma)^2.
// The field is compared with itself turned by the gyro over the window, not with the filter's
// attitude: a heading error that follows the rate (a gyro scale error against a slow heading
// correction) would look like a delay (measured: -10 ms on a simulated tumble on time).
struct MagnetometerDelay {
    bool estimate = true;         // false: prior_s as given
    double prior_s = 0.0;         // a known delay (PX4's EKF2_MAG_DELAY), the estimate's start
    double prior_sigma_s = 0.01;  // how far from prior_s the delay plausibly is
    double window_s = 0.5;        // the comparison window: long against the delay, short
                                  // against the gyro's drift
    // Whether the delay is estimated (a prior of no spread is a known delay, used as given).
    bool estimated() const { return estimate && prior_sigma_s > 0.0; }
};

// The gyro's scale factor per axis (docs/estimator.md, "The gyro's scale"): a consumer gyro
// reads 1-3 % off before calibration, and at 700 deg/s 1 % turns the estimate by 7 deg/s, which
// the accelerometer's sustained level then takes for kinetic acceleration. The true rate is
// omega = (1 + s) omega_reading (per axis) - b. With s estimated, the drift it leaves in the
// strapdown frame S (the MagnetometerDelay comparison) is linear in what is left of it:
//   d f_S / dt = [f_S]x R_S diag(omega_reading) s,
// so over the comparison's window nu = f_S - F_S = delta x + X s + noise with
// X = [F_S]x (K - K_bar), K = integral of R_S diag(omega_reading) dt, K_bar its window mean,
// solved jointly with the delay (both leave a drift that follows the turn) with the prior
// s = 0. Learned from readings of an undisturbed field while the board turns: the evidence grows
// with the turn, as the error does. The readings of one window share their errors (the field's
// calibration residual turns with the board as a scale error would, and a 1 uT residual in
// 50 reads as 2 %), so the prior is weighed as one reading per window, not per reading:
// (e / prior_sigma)^2 times the readings in a window, e the comparison's error per reading
// (attitude_ekf.cpp, kGyroScaleEvidenceNoise_uT). Measured on BROAD: weighed per
// reading the slow trials' estimates scattered by +-3 %, per window by +-0.3 %.
struct GyroScale {
    bool estimate = false;
    // How far from 1 a gyro's scale plausibly is [-]: the MPU-6050's data sheet allows +-3 %.
    double prior_sigma = 0.03;
    // Readings while the accelerometer's vibration (AccelerometerTrust::vibration_noise) is
    // above this [m/s^2, std per axis] are no evidence: a vibrating or knocked board turns
    // faster than the magnetometer's own filter follows at full gain, which reads as a scale
    // below 1 (BROAD's tapping trial learned -1.3 % on y from its knocks). A hand's motion stays
    // below it: on BROAD's undisturbed trials the median is 0.07-0.11 m/s^2 and the 99th
    // percentile of the fastest 0.42; the tapping trial's median is 0.41 (up to 10), a phone
    // vibrating beside the board gives 1.5. The measure is the readings' second differences, so
    // it is stated per reading at the board's rate (BROAD's 286 Hz here). 0: no evidence ever.
    // Measured whether or not `vibration_noise` weighs the accelerometer with it.
    double max_vibration_mps2 = 0.5;
};

struct AttitudeEkfConfig {
    std::string name = "paper";
    SampleGateConfig gate;
    // Process noise.
    double gyro_noise_density_radps_sqrthz = 0.005;  // white noise of the rate input
    // Noise that grows with the rate (scale-factor and misalignment errors): the angle random
    // walk's density is sqrt(N^2 + (kappa |omega|)^2) [kappa: 1/sqrt(Hz)]. 0 = off.
    double gyro_rate_noise_per_sqrthz = 0.0;
    Vec3 bias_beta_per_s = Vec3::Constant(0.01);   // Gauss-Markov inverse time constant
    Vec3 bias_sigma_radps = Vec3::Constant(0.01);  // steady-state std of the bias
    // Measurement noise, per axis, at 100 Hz.
    double acc_noise_mps2 = 0.1;
    double mag_noise_uT = 10.0;
    MagnetometerDelay mag_delay;
    GyroScale gyro_scale;
    KineticAccelerationNoise kinetic;
    AccelerometerTrust trust;
    // Earth field m_r in NED [uT]; learned from the first learn_duration_s when not given.
    std::optional<Vec3> mag_reference_ned_uT;
    double learn_duration_s = 1.0;
    // Initial covariance.
    double initial_attitude_sigma_rad = 0.1;
    double initial_bias_sigma_radps = 0.02;
    RobustExtensions robust;
};

class AttitudeEkf final : public AttitudeFilter {
  public:
    explicit AttitudeEkf(const AttitudeEkfConfig& config);

    std::string name() const override { return config_.name; }
    bool update(const ImuSample& sample) override;
    Quat attitude() const override { return ekf::fromVector(state_.x.head<4>()); }
    Vec3 gyroBias_radps() const override { return state_.x.tail<3>(); }
    // Until a first field reading gives the heading, at most kHeadingWait_s (attitude_filter.h),
    // the attitude is not reported: its heading would be arbitrary.
    bool initialised() const override {
        return state_.initialised && (state_.heading_set || state_.time_s >= kHeadingWait_s);
    }
    const RejectionCounts& rejections() const override { return rejections_; }
    std::optional<double> magnetometerDelay_s() const override;
    // The gyro's scale correction s per axis (GyroScale), while it is estimated.
    std::optional<Vec3> gyroScaleCorrection() const override;
    void reset() override;
    std::unique_ptr<AttitudeFilter> clone() const override {
        return std::make_unique<AttitudeEkf>(*this);
    }

    const AttitudeEkfConfig& config() const { return config_; }
    // Everything it has learned, for inspection (attitude_ekf_state.h).
    const AttitudeEkfState& state() const { return state_; }
    // Changes the parameters in place, keeping the state (live tuning).
    void setConfig(const AttitudeEkfConfig& config);
    // The paper's 7 x 7 covariance of x = [q, b], T P T^T (attitude_ekf_state.h).
    ekf::Matrix7 covariance() const;
    // The earth field the magnetometer is compared with, once known.
    std::optional<Vec3> magneticReference_uT() const;
    // Whether the last sample was at rest / had a disturbed field (robust extensions).
    bool atRest() const { return state_.rest.duration_s >= config_.robust.rest_time_s; }
    bool magDisturbed() const { return state_.disturbance.disturbed; }

  private:
    void initialise(const ImuSample& s);
    void resetCovariance();
    void updateStepConstants(double dt_s);
    // `c` for the interval dt_s, computed again only when dt_s changed.
    const AttitudeEkfState::IntervalConstants& intervalConstants(
        AttitudeEkfState::IntervalConstants& c, double dt_s) const;
    void predict(const Vec3& gyro_radps, double dt_s, bool gyro_saturated);
    void updateAccelerometer(const Vec3& acc_mps2, double dt_s);
    // The raw specific force's vibration variance (AccelerometerTrust::vibration_noise).
    void trackVibration(const Vec3& acc_mps2);
    // Body to strapdown frame, computed once per step however many use it.
    const Eigen::Matrix3d& strapdownRotation();
    // The specific force as the accelerometer update sees it (robust.acc_inertial_lowpass_s).
    Vec3 inertialLowpass(const Vec3& acc_mps2);
    // The reading turned back to the gyro's time by the delay's estimate (MagnetometerDelay);
    // interval_s: since the last reading. The reading's evidence of the delay is held until
    // the disturbance gate has judged it: addMagnetometerDelayEvidence() then takes it in.
    Vec3 alignMagnetometer(const Vec3& mag_uT, const Vec3& gyro_radps, double interval_s);
    void addMagnetometerDelayEvidence();
    // The delay's estimate, and the gyro's scale's when estimated (GyroScale), from the
    // evidence so far and the priors.
    void solveMagnetometerDelay();
    void solveDelayAndGyroScale();
    // K of GyroScale over this step, with the reading's rate before the scale correction.
    void integrateStrapdownRate(const Vec3& gyro_reading_radps, double dt_s);
    // Whether the field is compared with itself in the strapdown frame: for the delay's
    // estimate (MagnetometerDelay), the scale's (GyroScale) or both.
    bool comparingField() const;
    // The true rate by the scale's estimate, (1 + s) omega_reading (GyroScale), or the reading.
    Vec3 correctedRate(const Vec3& gyro_reading_radps) const;
    void updateMagnetometer(const Vec3& mag_uT, const Vec3& earth_uT, double dt_s);
    // earth_uT: the field turned into the earth frame by the current estimate, C(q) m.
    void updateHeading(const Vec3& mag_uT, const Vec3& earth_uT, double dt_s);
    void setReference(const Vec3& ned_uT);
    // Which sensor a body-vector update comes from: its R grows with its own sustained
    // innovation level (AccelerometerTrust).
    enum class BodyVectorSensor { Accelerometer, Magnetometer };
    // z = C(q)^T v_earth + noise, isotropic variance r; `still_r` is the still sensor's
    // variance: an update whose R (after the sustained level's growth) is more than twice it is
    // doubted and teaches no gyro bias (AccelerometerTrust).
    void updateBodyVector(BodyVectorSensor sensor, const Vec3& z, const Vec3& v_earth, double r,
                          bool tilt_only, double still_r,
                          const AttitudeEkfState::IntervalConstants& interval);
    // The factor min(max_growth, 1 + excess / accuracy^2)^2 by which a sustained innovation
    // multiplies R; updates `level_rad2` with this innovation angle (alpha: the interval's share
    // of the window).
    static double sustainedGrowth(double& level_rad2, double innovation_rad2,
                                  double own_variance_rad2, double inverse_accuracy2, double alpha,
                                  double max_growth);
    void updateRest(const Vec3& acc_mps2, const Vec3& gyro_radps, double dt_s);
    void learnReference(const Vec3& earth_uT, double dt_s);
    // Rotates the estimate (and P) about the earth's vertical: q <- q_z(angle) (x) q.
    void turnAboutVertical(double angle_rad);
    // The heading from one field reading, for a start without one.
    void alignHeading(const Vec3& earth_uT);
    bool magneticallyDisturbed(const Vec3& earth_uT, double dt_s);
    void symmetrise();

    AttitudeEkfConfig config_;
    // What the parameters give that the updates would otherwise divide by on every sample.
    struct DerivedParameters {
        double inverse_gravity_accuracy2 = 0.0;  // 1 / gravity_direction_accuracy_rad^2
        double inverse_field_accuracy2 = 0.0;    // 1 / field_direction_accuracy_rad^2
        double sin_dip_tolerance = 0.0;          // sin(robust.mag_dip_tolerance_rad)
        double mag_delay_prior_weight =
            0.0;  // w0 = (mag_noise / prior_sigma)^2 (MagnetometerDelay)
        double gyro_scale_prior_weight = 0.0;    // (e / prior_sigma)^2 (GyroScale)
        double gyro_scale_max_vibration2 = 0.0;  // GyroScale::max_vibration_mps2^2
        explicit DerivedParameters(const AttitudeEkfConfig& c);
    } derived_;
    SampleGate gate_;
    RejectionCounts rejections_;
    AttitudeEkfState state_;
};

}  // namespace imuwb
