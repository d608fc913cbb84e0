// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Everything the attitude EKF (attitude_ekf.h) learns while it runs, in one value: reset() is
// `state_ = {}`, a clone is a copy. Every member has its initial value here and nowhere else.

#include <optional>

#include "imuwb/ekf_model.h"
#include "imuwb/frames.h"

namespace imuwb {

// The filter's covariance is that of the error state [delta_theta, delta_b]: delta_theta the
// rotation of the body frame from the estimate to the truth, q_true = q (x) [1, delta_theta / 2]
// to first order, and delta_b the gyro bias's error (rad/s). The paper's 7 x 7 covariance of
// x = [q, b] is P7 = T P T^T with T = diag(1/2 tangentBasis(q), I) (ekf_model.h): the EKF keeps
// P7 q = 0 exactly (docs/estimator.md, "The covariance in the tangent space"), so P7 has rank 6
// and P holds all of it. Every step of the paper's EKF maps to one of P, exactly.
// P is stored padded to 8 x 8, delta_theta in rows 0-2 and delta_b in rows 4-6, rows and columns
// 3 and 7 zero: every column and each of its 4-row halves is then a whole number of AVX
// registers (Eigen's 6-row kernels split each column into a whole and a half register: 3 % more
// instructions). The filter's kernels are written for this layout (static_assert there).
using ErrorCovariance = Eigen::Matrix<double, 8, 8>;
using ErrorVector = Eigen::Matrix<double, 8, 1>;
inline constexpr int kAttitudeErrorRow = 0;
inline constexpr int kBiasErrorRow = 4;
struct AttitudeEkfState {
    bool initialised = false;
    bool heading_set = false;  // from a field reading (TRIAD at the start, or the first one)
    // x = [q, b] (ekf_model.h) and the covariance of its error state (above).
    ekf::State x = (ekf::State() << 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0).finished();
    ErrorCovariance p = ErrorCovariance::Zero();
    double time_s = 0.0;
    int steps_since_symmetrisation = 0;
    double mag_interval_s = 0.0;  // since the last magnetometer reading

    // What a measurement's weighing needs of its interval dt: a fixed-rate stream computes it
    // once, and no division by dt is left on the update's path (a division's latency is that of
    // a dozen multiplications).
    struct IntervalConstants {
        double dt_s = -1.0;            // < 0: not computed yet
        double reference_scale = 1.0;  // 0.01 s / dt: a variance stated at 100 Hz -> per reading
        double sustained_alpha = 1.0;  // dt / AccelerometerTrust::sustained_window_s (<= 1)
    };
    // Constants of the process model and of the accelerometer's measures that change only with
    // the IMU's step (and the parameters: setConfig() clears them).
    struct StepConstants : IntervalConstants {
        Vec3 bias_decay = Vec3::Ones();
        Vec3 bias_noise = Vec3::Zero();
        double kinetic_decay = 1.0;
        double inverse_dt = 1.0;               // 1 / dt [1/s]
        double kinetic_lowpass_alpha = 1.0;    // dt / (kinetic.lowpass_s + dt)
        double strapdown_lowpass_alpha = 1.0;  // dt / (robust.acc_inertial_lowpass_s + dt)
        double vibration_alpha = 1.0;          // dt / the vibration window (<= 1)
        double rest_mean_alpha = 1.0;          // dt / the rest detector's time constants (<= 1)
        double rest_rate_alpha = 1.0;
    } step;
    // The same for the magnetometer's interval (its readings may come on some samples only).
    IntervalConstants mag_step;

    // The kinetic-acceleration measures of the paper's noise model.
    struct Kinetic {
        double norm_peak_mps2 = 0.0;
        double jerk_peak_mps3 = 0.0;
        Vec3 lowpass_acc_mps2 = Vec3::Zero();
        Vec3 last_acc_mps2 = Vec3::Zero();
    } kinetic;

    // The strapdown frame of the accelerometer low-pass: body to that frame, and the filtered
    // specific force in it.
    struct Strapdown {
        ekf::Quat4 q = ekf::Quat4(1.0, 0.0, 0.0, 0.0);
        // q as a rotation matrix, for the accelerometer low-pass and the magnetometer's delay
        // alike (AttitudeEkf::strapdownRotation()); stale once q moved.
        Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
        bool rotation_current = true;
        Vec3 acc_mps2 = Vec3::Zero();
        bool started = false;
        long samples = 0;  // since the (re)start
    } strapdown;

    // The magnetometer's delay behind the gyro and what estimates it (MagnetometerDelay).
    struct MagnetometerDelay {
        double estimate_s = 0.0;
        double information = 0.0;             // sum |x|^2 [uT^2/s^2]
        double correlation = 0.0;             // sum x . nu [uT^2/s]
        long readings = 0;                    // in the two sums
        Vec3 mean_field_uT = Vec3::Zero();    // F_S, strapdown frame
        Vec3 mean_rate_radps = Vec3::Zero();  // Omega_S, at the same readings
        bool window_started = false;          // F_S and Omega_S hold a reading
        // This reading in the strapdown frame, until the disturbance gate has judged it.
        bool pending = false;
        Vec3 pending_field_uT = Vec3::Zero();
        Vec3 pending_rate_radps = Vec3::Zero();
        double pending_interval_s = 0.0;
    } mag_delay;

    // The gyro's scale correction and its evidence, from the same comparison (GyroScale).
    struct GyroScale {
        Vec3 estimate = Vec3::Zero();  // s: the true rate is (1 + s) times the reading
        // The window's regressor K - K_bar, kept as one matrix: each step adds K's increment,
        // each reading takes its share alpha off as the mean K_bar follows.
        Eigen::Matrix3d turn_from_mean = Eigen::Matrix3d::Zero();
        // The normal equations' parts beside the delay's two sums: sum X^T X, sum X^T x and
        // sum X^T nu, nu taken as if no correction had been applied (nu + X s), so that the
        // sums hold evidence of s itself whatever the estimate was at each reading.
        Eigen::Matrix3d information = Eigen::Matrix3d::Zero();  // [uT^2]
        Vec3 delay_cross = Vec3::Zero();                        // [uT^2/s]
        Vec3 correlation = Vec3::Zero();                        // [uT^2]
        long readings = 0;                                      // in the three sums
        double windows = 0.0;  // the evidence's length in windows: sum of interval / window
    } gyro_scale;

    // |g| as this accelerometer sees it (learned with the earth field).
    double gravity_mps2 = kStandardGravity_mps2;

    // The earth field m_r in NED once learned, adopted or taken from the configuration, with
    // what the magnetometer updates compare with, computed once.
    struct ReferenceField {
        Vec3 ned_uT = Vec3::Zero();
        double norm_uT = 0.0;
        double dip_sin = 0.0, dip_cos = 1.0;          // dip = atan2(m_d, |m_h|)
        double heading_cos = 1.0, heading_sin = 0.0;  // direction of m_h (north: 1, 0)
    };
    std::optional<ReferenceField> mag_reference;
    struct FieldLearning {
        Vec3 field_sum_uT = Vec3::Zero();
        double field_square_sum_uT2 = 0.0;  // sum of |e|^2 (the spread of the learned field)
        double acc_norm_sum_mps2 = 0.0;
        double time_s = 0.0;
        int count = 0;
    } learning;

    // The magnetic disturbance gate's tracking of a disturbed field.
    struct Disturbance {
        bool disturbed = false;
        double time_s = 0.0;          // how long the disturbed field has been steady
        double undisturbed_s = 1e9;   // how long the field has passed the gate
        Vec3 mean_uT = Vec3::Zero();  // the disturbed field, earth frame
        double variance_uT2 = 0.0;    // of the disturbed field about its mean
    } disturbance;

    // How the accelerometer was weighed (AccelerometerTrust).
    struct AccelerometerWeight {
        Vec3 previous_mps2 = Vec3::Zero(), before_previous_mps2 = Vec3::Zero();
        int history = 0;                       // raw samples in the two above (0..2)
        double vibration_variance_mps2 = 0.0;  // per axis, per sample
        double clipping_holdoff_s = 0.0;       // time left without the accelerometer
        double innovation_level_rad2 = 0.0;    // mean square of the innovation angle
        double last_innovation_rad = 0.0;
        double noise_inflation = 1.0;  // the last update's R over the still sensor's
        bool doubted = false;          // the last update taught no bias
    } acc_weight;

    // How the three-axis magnetometer update was weighed (AccelerometerTrust).
    struct FieldWeight {
        double innovation_level_rad2 = 0.0;  // mean square of the innovation angle
    } field_weight;

    // Rest detection.
    struct Rest {
        double duration_s = 0.0;
        Vec3 acc_mean_mps2 = Vec3::Zero();
        Vec3 gyro_mean_radps = Vec3::Zero();  // raw reading, bias included, over kRestRateTau_s
    } rest;
};

}  // namespace imuwb
