// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// A board's calibration: the corrections applied to raw readings before any filter sees them,
// every parameter with its standard deviation (0 where it is exact, e.g. a simulator's truth).
// Models (frames: see frames.h):
//   magnetometer:  m_cal = R W (m_raw - b)   b hard iron [uT], W soft iron (symmetric positive
//                                            definite, dimensionless), B field norm [uT],
//                                            R = exp([r]x) the rotation from the magnetometer's
//                                            axes to the accelerometer's (body) axes, r the
//                                            rotation vector [rad] (identity when not fitted)
//   accelerometer: a_cal = T K (a_raw - b)   b bias [m/s^2], K = diag(scale), T lower
//                                            unit-triangular with T(1,0), T(2,0), T(2,1) =
//                                            misalignment [rad]
//   gyroscope:     w_cal = T K (w_raw - b)   b bias [rad/s], K = diag(scale), T unit-diagonal
//                                            with the six off-diagonal entries (0,1), (0,2),
//                                            (1,0), (1,2), (2,0), (2,1) = misalignment [rad] of
//                                            the gyro axes against the accelerometer's (the
//                                            body frame), as in imu_tk (Tedaldi, Pretto,
//                                            Menegatti, ICRA 2014)

#include <algorithm>
#include <array>
#include <optional>
#include <string>

#include "imuwb/calib/board_rotation.h"
#include "imuwb/imu_sample.h"

namespace imuwb::calib {

using Vec6 = Eigen::Matrix<double, 6, 1>;

// T K of the accelerometer model from the scale factors and the three misalignment angles.
Eigen::Matrix3d accelerometerCorrection(const Vec3& scale, const Vec3& misalignment_rad);
// T K of the gyro model from the scale factors and the six misalignment angles.
Eigen::Matrix3d gyroCorrection(const Vec3& scale, const Vec6& misalignment_rad);
// R of the magnetometer model from its rotation vector.
Eigen::Matrix3d magnetometerAlignment(const Vec3& rotation_vector_rad);

struct MagnetometerCalibration {
    Vec3 hard_iron_uT = Vec3::Zero();
    Vec3 hard_iron_sigma_uT = Vec3::Zero();
    Eigen::Matrix3d soft_iron = Eigen::Matrix3d::Identity();
    Eigen::Matrix3d soft_iron_sigma = Eigen::Matrix3d::Zero();
    double field_norm_uT = 0.0;
    double field_norm_sigma_uT = 0.0;
    Vec3 alignment_rad = Vec3::Zero();
    Vec3 alignment_sigma_rad = Vec3::Zero();
    // R W.
    Eigen::Matrix3d correctionMatrix() const;
};

struct AccelerometerCalibration {
    Vec3 bias_mps2 = Vec3::Zero();
    Vec3 bias_sigma_mps2 = Vec3::Zero();
    Vec3 scale = Vec3::Ones();
    Vec3 scale_sigma = Vec3::Zero();
    Vec3 misalignment_rad = Vec3::Zero();
    Vec3 misalignment_sigma_rad = Vec3::Zero();
    // T K.
    Eigen::Matrix3d correctionMatrix() const;
};

struct GyroCalibration {
    Vec3 bias_radps = Vec3::Zero();
    Vec3 bias_sigma_radps = Vec3::Zero();
    Vec3 scale = Vec3::Ones();
    Vec3 scale_sigma = Vec3::Zero();
    Vec6 misalignment_rad = Vec6::Zero();
    Vec6 misalignment_sigma_rad = Vec6::Zero();
    // T K.
    Eigen::Matrix3d correctionMatrix() const;
};

// The gyro's noise per axis (gyro_noise_fit.h): what the EKF's process noise is made of.
struct GyroNoiseCalibration {
    Vec3 white_noise_radps_sqrthz = Vec3::Zero();  // angle random walk
    Vec3 white_noise_sigma = Vec3::Zero();
    Vec3 bias_instability_radps = Vec3::Zero();
    Vec3 bias_instability_sigma = Vec3::Zero();
    Vec3 rate_random_walk_radps_sqrts = Vec3::Zero();
    Vec3 rate_random_walk_sigma = Vec3::Zero();
    Vec3 gm_sigma_radps = Vec3::Zero();  // stationary std of the Gauss-Markov bias
    Vec3 gm_sigma_sigma = Vec3::Zero();
    Vec3 gm_beta_per_s = Vec3::Zero();  // its inverse correlation time
    Vec3 gm_beta_sigma = Vec3::Zero();
    // The 95 % interval of beta (gauss_markov_likelihood.h); zero where it is not known.
    Vec3 gm_beta_low_per_s = Vec3::Zero();
    Vec3 gm_beta_high_per_s = Vec3::Zero();
    bool hasBetaInterval() const { return (gm_beta_high_per_s.array() > 0.0).all(); }
};

// Where the calibration's data came from.
struct CalibrationSource {
    std::string file;
    std::size_t samples = 0;
    double t_begin_s = 0.0;
    double t_end_s = 0.0;
};

// One axis's bias against temperature: sum_k coefficients[k] (T - T_ref)^k (thermal_fit.h).
struct ThermalPolynomial {
    int order = 0;  // 0..3, the highest power fitted
    Eigen::Vector4d coefficients = Eigen::Vector4d::Zero();
    Eigen::Vector4d sigma = Eigen::Vector4d::Zero();
    double operator()(double d) const {
        return coefficients(0) +
               d * (coefficients(1) + d * (coefficients(2) + d * coefficients(3)));
    }
};

// Bias against temperature (thermal_fit.h), in body axes like the rest of the profile.
struct ThermalCalibration {
    double reference_C = 25.0, min_C = 0.0, max_C = 0.0;  // T_ref and the calibrated range
    std::array<ThermalPolynomial, 3> gyro_radps;          // absolute bias
    std::array<ThermalPolynomial, 3> accel_mps2;          // change from T_ref (c0 = 0)
    bool has_gyro = false, has_accel = false;
    double clamp(double t_C) const { return std::clamp(t_C, min_C, max_C); }
    Vec3 gyroBias(double t_C) const;            // at clamp(T)
    Vec3 accelerometerShift(double t_C) const;  // at clamp(T)
};

struct CalibrationProfile {
    // 2: gyro model T K (w_raw - b) (version 1 had S^-1 (w_raw - b), read as K = S^-1) and the
    // magnetometer's alignment.
    static constexpr int kSchemaVersion = 2;
    std::string board;
    std::string created_utc;  // ISO 8601
    CalibrationSource source;
    std::optional<MagnetometerCalibration> magnetometer;
    std::optional<AccelerometerCalibration> accelerometer;
    std::optional<GyroCalibration> gyroscope;
    std::optional<GyroNoiseCalibration> gyroscope_noise;
    // Where present and a sample has a temperature, the gyro's bias is its polynomial's and the
    // accelerometer's bias moves by its shift (both at the temperature clamped to the range).
    std::optional<ThermalCalibration> thermal;
    // The sensor's rotation on the board under which the sections were fitted (they are in
    // body axes): applied to the samples before the Corrector, never by it.
    BoardRotation board_rotation;
};

// A profile's corrections with their matrices formed once, for the per-sample path.
class Corrector {
  public:
    explicit Corrector(const CalibrationProfile& profile);
    ImuSample operator()(const ImuSample& raw) const;

  private:
    std::optional<std::pair<Eigen::Matrix3d, Vec3>> mag_, acc_, gyro_;  // matrix, offset
    std::optional<ThermalCalibration> thermal_;
};

// Corrects one raw sample with whatever parts the profile has (a Corrector made once).
ImuSample applyCalibration(const CalibrationProfile& profile, const ImuSample& raw);

// Checks the physical sanity of a profile: finite numbers; W symmetric positive definite with
// eigenvalues within 0.2..5; hard iron within +-5000 uT; field norm within 1..1000 uT;
// accelerometer bias within +-20 m/s^2, gyro bias within +-10 rad/s; scales within 0.5..2;
// misalignments below 0.2 rad; sigmas non-negative. Returns an empty string when valid,
// otherwise "<field>: <what is wrong>" for the first problem.
std::string validationError(const CalibrationProfile& profile);

}  // namespace imuwb::calib
