// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// A board's calibration: the corrections applied to raw readings before any filter sees them,
// every parameter with its standard deviation (0 where it is exact, e.g. a simulator's truth).
// Models (frames: see frames.h):
//   magnetometer:  m_cal = W (m_raw - b)     b hard iron [uT], W soft iron (symmetric positive
//                                            definite, dimensionless), B field norm [uT]
//   accelerometer: a_cal = T K (a_raw - b)   b bias [m/s^2], K = diag(scale), T lower
//                                            unit-triangular with T(1,0), T(2,0), T(2,1) =
//                                            misalignment [rad]
//   gyroscope:     w_cal = S^-1 (w_raw - b)  b bias [rad/s], S = diag(scale)

#include <optional>
#include <string>

#include "imuwb/imu_sample.h"

namespace imuwb::calib {

// T K of the accelerometer model from the scale factors and the three misalignment angles.
Eigen::Matrix3d accelerometerCorrection(const Vec3& scale, const Vec3& misalignment_rad);

struct MagnetometerCalibration {
    Vec3 hard_iron_uT = Vec3::Zero();
    Vec3 hard_iron_sigma_uT = Vec3::Zero();
    Eigen::Matrix3d soft_iron = Eigen::Matrix3d::Identity();
    Eigen::Matrix3d soft_iron_sigma = Eigen::Matrix3d::Zero();
    double field_norm_uT = 0.0;
    double field_norm_sigma_uT = 0.0;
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
};

// Where the calibration's data came from.
struct CalibrationSource {
    std::string file;
    std::size_t samples = 0;
    double t_begin_s = 0.0;
    double t_end_s = 0.0;
};

struct CalibrationProfile {
    static constexpr int kSchemaVersion = 1;
    std::string board;
    std::string created_utc;  // ISO 8601
    CalibrationSource source;
    std::optional<MagnetometerCalibration> magnetometer;
    std::optional<AccelerometerCalibration> accelerometer;
    std::optional<GyroCalibration> gyroscope;
};

// Corrects one raw sample with whatever parts the profile has.
ImuSample applyCalibration(const CalibrationProfile& profile, const ImuSample& raw);

// Checks the physical sanity of a profile (finite numbers, W symmetric positive definite,
// scales within 0.5..2, sigmas non-negative). Returns an empty string when valid, otherwise
// "<field>: <what is wrong>" for the first problem.
std::string validationError(const CalibrationProfile& profile);

}  // namespace imuwb::calib
