// SPDX-License-Identifier: GPL-3.0-or-later
#include "imuwb/sim/sensor_model.h"

#include "imuwb/calib/calibration_profile.h"

#include <Eigen/Eigenvalues>
#include <numbers>
#include <random>
#include <stdexcept>

namespace imuwb::sim {

Eigen::Matrix3d AccelErrors::correction() const {
    return calib::accelerometerCorrection(scale, misalignment_rad);
}

Eigen::Matrix3d GyroErrors::correction() const {
    return calib::gyroCorrection(scale, misalignment_rad);
}

Eigen::Matrix3d MagErrors::correction() const {
    return calib::magnetometerAlignment(alignment_rad) * soft_iron;
}

bool isSensorProfile(const std::string& p) {
    return p == "ideal" || p == "calibrated" || p == "raw";
}

SensorModel makeSensorModel(const std::string& profile, unsigned long seed) {
    if (!isSensorProfile(profile))
        throw std::invalid_argument("unknown sensor profile '" + profile +
                                    "' (known: ideal, calibrated, raw)");
    SensorModel m;
    m.profile = profile;
    if (profile == "ideal") return m;

    constexpr double kDeg = std::numbers::pi / 180.0;
    std::mt19937_64 rng(seed * 0x9E3779B97F4A7C15ULL + 7);
    std::normal_distribution<double> normal(0.0, 1.0);
    std::uniform_real_distribution<double> unit(-1.0, 1.0);
    auto uniformVec = [&](double half_width) -> Vec3 {
        return Vec3(unit(rng), unit(rng), unit(rng)) * half_width;
    };

    // A calibrated cheap MEMS board (MPU-9250 class): accelerometer 300 ug/sqrt(Hz) at ~50 Hz
    // bandwidth, gyro 0.01 deg/s/sqrt(Hz), a turn-on gyro bias of 0.5 deg/s std (not removed by
    // a calibration: it changes at every power-up) drifting as Gauss-Markov with 0.02 deg/s
    // stationary std and 200-400 s correlation times, magnetometer 0.3 uT.
    m.acc.noise_mps2 = 0.03;
    m.gyro.noise_density_radps_sqrthz = 0.01 * kDeg;
    m.gyro.beta_per_s = Vec3(1.0 / 200.0, 1.0 / 300.0, 1.0 / 400.0);
    m.gyro.bias_sigma_radps = Vec3::Constant(0.02 * kDeg);
    for (int i = 0; i < 3; ++i) {
        m.gyro.turn_on_bias_radps(i) = 0.5 * kDeg * normal(rng);
        m.gyro.initial_bias_radps(i) = m.gyro.bias_sigma_radps(i) * normal(rng);
    }
    m.mag.noise_uT = 0.3;
    if (profile == "calibrated") return m;

    // Before calibration.
    m.acc.bias_mps2 = uniformVec(0.1 * kStandardGravity_mps2);
    m.acc.scale = Vec3::Ones() + uniformVec(0.05);
    m.acc.misalignment_rad = uniformVec(1.0 * kDeg);
    m.gyro.scale = Vec3::Ones() + uniformVec(0.02);
    const double field = m.earth_field_ned_uT.norm();
    const Vec3 dir = Vec3(normal(rng), normal(rng), normal(rng)).normalized();
    m.mag.hard_iron_uT = dir * field * (0.5 + 1.25 * (unit(rng) + 1.0));  // 0.5x .. 3x the field
    Eigen::Matrix3d w = Eigen::Matrix3d::Identity();
    w.diagonal() += uniformVec(0.2);
    w(0, 1) = w(1, 0) = 0.1 * unit(rng);
    w(0, 2) = w(2, 0) = 0.1 * unit(rng);
    w(1, 2) = w(2, 1) = 0.1 * unit(rng);
    // Symmetric by construction; keep it positive definite with some margin.
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(w);
    if (eig.eigenvalues().minCoeff() < 0.5)
        w += (0.5 - eig.eigenvalues().minCoeff()) * Eigen::Matrix3d::Identity();
    m.mag.soft_iron = w;
    // Drawn last so that the errors above stay what they were before these were modelled.
    for (int i = 0; i < 6; ++i) m.gyro.misalignment_rad(i) = 1.0 * kDeg * unit(rng);
    m.mag.alignment_rad = uniformVec(2.0 * kDeg);
    constexpr double kMg = kStandardGravity_mps2 / 1000.0;
    for (int i = 0; i < 3; ++i) {
        m.thermal.gyro_radps.row(i) =
            Vec3(0.02 * kDeg * unit(rng), 2e-4 * kDeg * unit(rng), 5e-6 * kDeg * unit(rng));
        m.thermal.accel_mps2.row(i) =
            Vec3(0.3 * kMg * unit(rng), 3e-3 * kMg * unit(rng), 5e-5 * kMg * unit(rng));
    }
    return m;
}

}  // namespace imuwb::sim
