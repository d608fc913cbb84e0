// SPDX-License-Identifier: GPL-3.0-or-later
#include "imuwb/calib/calibration_profile.h"

#include <Eigen/Eigenvalues>
#include <cmath>

namespace imuwb::calib {

Eigen::Matrix3d accelerometerCorrection(const Vec3& scale, const Vec3& misalignment_rad) {
    Eigen::Matrix3d t = Eigen::Matrix3d::Identity();
    t(1, 0) = misalignment_rad(0);
    t(2, 0) = misalignment_rad(1);
    t(2, 1) = misalignment_rad(2);
    return t * scale.asDiagonal();
}

Eigen::Matrix3d AccelerometerCalibration::correctionMatrix() const {
    return accelerometerCorrection(scale, misalignment_rad);
}

ImuSample applyCalibration(const CalibrationProfile& p, const ImuSample& raw) {
    ImuSample s = raw;
    if (p.magnetometer)
        s.mag_uT = p.magnetometer->soft_iron * (raw.mag_uT - p.magnetometer->hard_iron_uT);
    if (p.accelerometer)
        s.acc_mps2 =
            p.accelerometer->correctionMatrix() * (raw.acc_mps2 - p.accelerometer->bias_mps2);
    if (p.gyroscope)
        s.gyro_radps = (raw.gyro_radps - p.gyroscope->bias_radps).cwiseQuotient(p.gyroscope->scale);
    return s;
}

namespace {

template <class M>
std::string checkSigma(const M& sigma, const std::string& field) {
    if (!sigma.allFinite() || (sigma.array() < 0.0).any())
        return field + ": standard deviations must be finite and not negative";
    return {};
}

std::string checkScale(const Vec3& scale, const std::string& field) {
    if (!scale.allFinite() || (scale.array() < 0.5).any() || (scale.array() > 2.0).any())
        return field + ": scale factors must lie within 0.5 .. 2";
    return {};
}

}  // namespace

std::string validationError(const CalibrationProfile& p) {
    std::string e;
    if (p.magnetometer) {
        const MagnetometerCalibration& m = *p.magnetometer;
        if (!m.hard_iron_uT.allFinite()) return "magnetometer.hard_iron_uT: not finite";
        if (!m.soft_iron.allFinite()) return "magnetometer.soft_iron: not finite";
        if ((m.soft_iron - m.soft_iron.transpose()).cwiseAbs().maxCoeff() >
            1e-9 * m.soft_iron.norm())
            return "magnetometer.soft_iron: not symmetric";
        if (Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(m.soft_iron).eigenvalues().minCoeff() <=
            0.0)
            return "magnetometer.soft_iron: not positive definite";
        if (!(m.field_norm_uT >= 0.0) || !std::isfinite(m.field_norm_uT))
            return "magnetometer.field_norm_uT: must be a finite, non-negative field strength";
        if (!(e = checkSigma(m.hard_iron_sigma_uT, "magnetometer.hard_iron_uT")).empty()) return e;
        if (!(e = checkSigma(m.soft_iron_sigma, "magnetometer.soft_iron")).empty()) return e;
        if (!(m.field_norm_sigma_uT >= 0.0)) return "magnetometer.field_norm_uT: negative sigma";
    }
    if (p.accelerometer) {
        const AccelerometerCalibration& a = *p.accelerometer;
        if (!a.bias_mps2.allFinite()) return "accelerometer.bias_mps2: not finite";
        if (!(e = checkScale(a.scale, "accelerometer.scale")).empty()) return e;
        if (!a.misalignment_rad.allFinite() || (a.misalignment_rad.cwiseAbs().array() > 0.2).any())
            return "accelerometer.misalignment_rad: must be finite and below 0.2 rad";
        if (!(e = checkSigma(a.bias_sigma_mps2, "accelerometer.bias_mps2")).empty()) return e;
        if (!(e = checkSigma(a.scale_sigma, "accelerometer.scale")).empty()) return e;
        if (!(e = checkSigma(a.misalignment_sigma_rad, "accelerometer.misalignment_rad")).empty())
            return e;
    }
    if (p.gyroscope) {
        const GyroCalibration& g = *p.gyroscope;
        if (!g.bias_radps.allFinite()) return "gyroscope.bias_radps: not finite";
        if (!(e = checkScale(g.scale, "gyroscope.scale")).empty()) return e;
        if (!(e = checkSigma(g.bias_sigma_radps, "gyroscope.bias_radps")).empty()) return e;
        if (!(e = checkSigma(g.scale_sigma, "gyroscope.scale")).empty()) return e;
    }
    return {};
}

}  // namespace imuwb::calib
