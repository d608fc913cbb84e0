// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// The simulated board's sensor errors. Each model is written in the calibration's own terms
// (the correction that undoes it), so a fit can be compared with these numbers directly:
//   accelerometer: a_cal = T K (a_raw - b)   =>  a_raw = (T K)^-1 f + b + noise
//   gyroscope:     w_cal = T_g K_g (w_raw - b)  =>  w_raw = (T_g K_g)^-1 omega + b_0 + b_gm(t) +
//                  noise, b_0 the turn-on bias (a random constant), b_gm first-order
//                  Gauss-Markov: db/dt = -beta b + w, stationary std sigma, per axis
//   magnetometer:  m_cal = R W (m_raw - b)   =>  m_raw = W^-1 R^T m + b + noise
// with T lower unit-triangular (misalignment), K diagonal (scale), T_g unit-diagonal (six
// misalignment angles), W symmetric positive definite, R a rotation (calibration_profile.h).

#include <string>

#include "imuwb/frames.h"

namespace imuwb::sim {

struct AccelErrors {
    Vec3 bias_mps2 = Vec3::Zero();
    Vec3 scale = Vec3::Ones();             // K diagonal
    Vec3 misalignment_rad = Vec3::Zero();  // T(1,0), T(2,0), T(2,1)
    double noise_mps2 = 0.0;               // white noise std per sample
    Eigen::Matrix3d correction() const;    // T K
};

struct GyroErrors {
    Vec3 scale = Vec3::Ones();  // K_g diagonal
    Eigen::Matrix<double, 6, 1> misalignment_rad = Eigen::Matrix<double, 6, 1>::Zero();
    Vec3 beta_per_s = Vec3::Constant(1.0 / 300.0);
    Vec3 turn_on_bias_radps = Vec3::Zero();   // b_0
    Vec3 bias_sigma_radps = Vec3::Zero();     // stationary std of the Gauss-Markov part
    Vec3 initial_bias_radps = Vec3::Zero();   // b_gm(0)
    double noise_density_radps_sqrthz = 0.0;  // white (angle random walk)
    Eigen::Matrix3d correction() const;       // T_g K_g
};

struct MagErrors {
    Vec3 hard_iron_uT = Vec3::Zero();
    Eigen::Matrix3d soft_iron = Eigen::Matrix3d::Identity();  // W
    Vec3 alignment_rad = Vec3::Zero();                        // R as a rotation vector
    double noise_uT = 0.0;
    Eigen::Matrix3d correction() const;  // R W
};

// Bias against temperature, added to the readings when the session has a temperature:
//   b(T) = sum_k c_k (T - reference_C)^k, k = 1..3, per axis (row = axis, column = k - 1).
struct ThermalErrors {
    double reference_C = 25.0;
    Eigen::Matrix3d gyro_radps = Eigen::Matrix3d::Zero();  // [rad/s / K^k]
    Eigen::Matrix3d accel_mps2 = Eigen::Matrix3d::Zero();  // [m/s^2 / K^k]
    Vec3 gyroBias(double t_C) const { return gyro_radps * powers(t_C); }
    Vec3 accelerometerBias(double t_C) const { return accel_mps2 * powers(t_C); }
    Vec3 powers(double t_C) const {
        const double d = t_C - reference_C;
        return {d, d * d, d * d * d};
    }
};

struct SensorModel {
    std::string profile = "calibrated";
    AccelErrors acc;
    GyroErrors gyro;
    MagErrors mag;
    ThermalErrors thermal;
    Vec3 earth_field_ned_uT = Vec3(25.0, 0.0, 43.3);  // 50 uT, 60 deg dip
    double gravity_mps2 = kStandardGravity_mps2;
    // 12-bit quantisation over each sensor's full scale (0 = off). Every reading saturates at
    // its sensor's full scale, as a real sensor's does.
    int quantisation_bits = 0;
    double acc_range_mps2 = 16.0 * kStandardGravity_mps2;  // a flight controller's IMU
    double gyro_range_radps = 8.727;                       // 500 deg/s
    double mag_range_uT = 1200.0;
};

// "ideal": no error at all; "calibrated": a calibrated cheap MEMS board (noise and the gyro's
// Gauss-Markov bias only); "raw": the same board before calibration (hard iron up to 3x the
// field, soft iron up to 20 %, accelerometer bias up to 0.1 g, scale up to 5 %,
// misalignment, gyro scale and misalignment up to 2 % and 1 deg, the magnetometer turned up to
// 2 deg against the accelerometer; a cubic bias against temperature, about 0.02 deg/s and
// 0.3 mg per kelvin with curvature, as MEMS parts drift). The random parts are drawn from
// `seed`.
SensorModel makeSensorModel(const std::string& profile, unsigned long seed);
bool isSensorProfile(const std::string& profile);

}  // namespace imuwb::sim
