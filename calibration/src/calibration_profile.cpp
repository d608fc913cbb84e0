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

Eigen::Matrix3d gyroCorrection(const Vec3& scale, const Vec6& m) {
    Eigen::Matrix3d t;
    t << 1.0, m(0), m(1), m(2), 1.0, m(3), m(4), m(5), 1.0;
    return t * scale.asDiagonal();
}

Eigen::Matrix3d magnetometerAlignment(const Vec3& r) {
    const double angle = r.norm();
    if (angle == 0.0) return Eigen::Matrix3d::Identity();
    return Eigen::AngleAxisd(angle, r / angle).toRotationMatrix();
}

Eigen::Matrix3d AccelerometerCalibration::correctionMatrix() const {
    return accelerometerCorrection(scale, misalignment_rad);
}

Eigen::Matrix3d GyroCalibration::correctionMatrix() const {
    return gyroCorrection(scale, misalignment_rad);
}

Eigen::Matrix3d MagnetometerCalibration::correctionMatrix() const {
    return magnetometerAlignment(alignment_rad) * soft_iron;
}

Corrector::Corrector(const CalibrationProfile& p) {
    if (p.magnetometer)
        mag_.emplace(p.magnetometer->correctionMatrix(), p.magnetometer->hard_iron_uT);
    if (p.accelerometer)
        acc_.emplace(p.accelerometer->correctionMatrix(), p.accelerometer->bias_mps2);
    if (p.gyroscope) gyro_.emplace(p.gyroscope->correctionMatrix(), p.gyroscope->bias_radps);
    thermal_ = p.thermal;
}

ImuSample Corrector::operator()(const ImuSample& raw) const {
    ImuSample s = raw;
    // A zero field is no reading (sample_gate.h): it stays none.
    if (mag_ && raw.hasMagnetometerReading()) s.mag_uT = mag_->first * (raw.mag_uT - mag_->second);
    const bool thermal = thermal_ && raw.hasTemperature();
    Vec3 acc_bias = acc_ ? acc_->second : Vec3::Zero();
    if (thermal && thermal_->has_accel) acc_bias += thermal_->accelerometerShift(raw.temp_C);
    if (acc_ || (thermal && thermal_->has_accel))
        s.acc_mps2 = (acc_ ? acc_->first : Eigen::Matrix3d::Identity()) * (raw.acc_mps2 - acc_bias);
    const Vec3 gyro_bias = thermal && thermal_->has_gyro ? thermal_->gyroBias(raw.temp_C)
                           : gyro_                       ? gyro_->second
                                                         : Vec3::Zero();
    if (gyro_ || (thermal && thermal_->has_gyro))
        s.gyro_radps =
            (gyro_ ? gyro_->first : Eigen::Matrix3d::Identity()) * (raw.gyro_radps - gyro_bias);
    return s;
}

Vec3 ThermalCalibration::gyroBias(double t_C) const {
    const double d = clamp(t_C) - reference_C;
    return {gyro_radps[0](d), gyro_radps[1](d), gyro_radps[2](d)};
}

Vec3 ThermalCalibration::accelerometerShift(double t_C) const {
    const double d = clamp(t_C) - reference_C;
    return {accel_mps2[0](d), accel_mps2[1](d), accel_mps2[2](d)};
}

ImuSample applyCalibration(const CalibrationProfile& p, const ImuSample& raw) {
    return Corrector(p)(raw);
}

namespace {

// Physical plausibility (issue 14, point 5): beyond these no sensor reads, so a profile that
// holds them is damaged or not a profile. Generous: a raw board's errors are far inside.
constexpr double kMaxHardIron_uT = 5000.0;  // full scale of the common magnetometers
constexpr double kMinSoftIronEigenvalue = 0.2, kMaxSoftIronEigenvalue = 5.0;
constexpr double kMinFieldNorm_uT = 1.0, kMaxFieldNorm_uT = 1000.0;
constexpr double kMaxAccelBias_mps2 = 20.0;
constexpr double kMaxGyroBias_radps = 10.0;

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

template <class V>
std::string checkSmallAngles(const V& angles, const std::string& field) {
    if (!angles.allFinite() || (angles.cwiseAbs().array() > 0.2).any())
        return field + ": must be finite and below 0.2 rad";
    return {};
}

}  // namespace

std::string validationError(const CalibrationProfile& p) {
    std::string e;
    if (p.magnetometer) {
        const MagnetometerCalibration& m = *p.magnetometer;
        if (!m.hard_iron_uT.allFinite()) return "magnetometer.hard_iron_uT: not finite";
        if (m.hard_iron_uT.cwiseAbs().maxCoeff() > kMaxHardIron_uT)
            return "magnetometer.hard_iron_uT: beyond a magnetometer's range (|b| <= 5000 uT)";
        if (!m.soft_iron.allFinite()) return "magnetometer.soft_iron: not finite";
        if ((m.soft_iron - m.soft_iron.transpose()).cwiseAbs().maxCoeff() >
            1e-9 * m.soft_iron.norm())
            return "magnetometer.soft_iron: not symmetric";
        const Vec3 eigenvalues =
            Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(m.soft_iron).eigenvalues();
        if (eigenvalues.minCoeff() <= 0.0) return "magnetometer.soft_iron: not positive definite";
        if (eigenvalues.minCoeff() < kMinSoftIronEigenvalue ||
            eigenvalues.maxCoeff() > kMaxSoftIronEigenvalue)
            return "magnetometer.soft_iron: its eigenvalues must lie within 0.2 .. 5 (a stretch "
                   "of the sphere beyond that is not soft iron)";
        if (!(m.field_norm_uT >= kMinFieldNorm_uT && m.field_norm_uT <= kMaxFieldNorm_uT))
            return "magnetometer.field_norm_uT: must be a field strength within 1 .. 1000 uT "
                   "(the earth's is 25 .. 65)";
        if (!(e = checkSigma(m.hard_iron_sigma_uT, "magnetometer.hard_iron_uT")).empty()) return e;
        if (!(e = checkSigma(m.soft_iron_sigma, "magnetometer.soft_iron")).empty()) return e;
        if (!(m.field_norm_sigma_uT >= 0.0)) return "magnetometer.field_norm_uT: negative sigma";
        if (!(e = checkSmallAngles(m.alignment_rad, "magnetometer.alignment_rad")).empty())
            return e;
        if (!(e = checkSigma(m.alignment_sigma_rad, "magnetometer.alignment_rad")).empty())
            return e;
    }
    if (p.accelerometer) {
        const AccelerometerCalibration& a = *p.accelerometer;
        if (!a.bias_mps2.allFinite() || a.bias_mps2.cwiseAbs().maxCoeff() > kMaxAccelBias_mps2)
            return "accelerometer.bias_mps2: must be finite and within +-20 m/s^2 (about 2 g)";
        if (!(e = checkScale(a.scale, "accelerometer.scale")).empty()) return e;
        if (!(e = checkSmallAngles(a.misalignment_rad, "accelerometer.misalignment_rad")).empty())
            return e;
        if (!(e = checkSigma(a.bias_sigma_mps2, "accelerometer.bias_mps2")).empty()) return e;
        if (!(e = checkSigma(a.scale_sigma, "accelerometer.scale")).empty()) return e;
        if (!(e = checkSigma(a.misalignment_sigma_rad, "accelerometer.misalignment_rad")).empty())
            return e;
    }
    if (p.gyroscope) {
        const GyroCalibration& g = *p.gyroscope;
        if (!g.bias_radps.allFinite() || g.bias_radps.cwiseAbs().maxCoeff() > kMaxGyroBias_radps)
            return "gyroscope.bias_radps: must be finite and within +-10 rad/s (573 deg/s)";
        if (!(e = checkScale(g.scale, "gyroscope.scale")).empty()) return e;
        if (!(e = checkSigma(g.bias_sigma_radps, "gyroscope.bias_radps")).empty()) return e;
        if (!(e = checkSigma(g.scale_sigma, "gyroscope.scale")).empty()) return e;
        if (!(e = checkSmallAngles(g.misalignment_rad, "gyroscope.misalignment_rad")).empty())
            return e;
        if (!(e = checkSigma(g.misalignment_sigma_rad, "gyroscope.misalignment_rad")).empty())
            return e;
    }
    if (p.gyroscope_noise) {
        const GyroNoiseCalibration& n = *p.gyroscope_noise;
        const std::pair<const Vec3*, const char*> values[] = {
            {&n.white_noise_radps_sqrthz, "white_noise_radps_sqrthz"},
            {&n.white_noise_sigma, "white_noise_radps_sqrthz (sigma)"},
            {&n.bias_instability_radps, "bias_instability_radps"},
            {&n.bias_instability_sigma, "bias_instability_radps (sigma)"},
            {&n.rate_random_walk_radps_sqrts, "rate_random_walk_radps_sqrts"},
            {&n.rate_random_walk_sigma, "rate_random_walk_radps_sqrts (sigma)"},
            {&n.gm_sigma_radps, "gauss_markov_sigma_radps"},
            {&n.gm_sigma_sigma, "gauss_markov_sigma_radps (sigma)"},
            {&n.gm_beta_per_s, "gauss_markov_beta_per_s"},
            {&n.gm_beta_sigma, "gauss_markov_beta_per_s (sigma)"},
            {&n.gm_beta_low_per_s, "gauss_markov_beta_interval_95_per_s.low"},
            {&n.gm_beta_high_per_s, "gauss_markov_beta_interval_95_per_s.high"}};
        for (const auto& [v, name] : values)
            if (!v->allFinite() || (v->array() < 0.0).any())
                return std::string("gyroscope_noise.") + name + ": must be finite and not negative";
        if (n.hasBetaInterval() && ((n.gm_beta_low_per_s.array() > n.gm_beta_per_s.array()).any() ||
                                    (n.gm_beta_per_s.array() > n.gm_beta_high_per_s.array()).any()))
            return "gyroscope_noise.gauss_markov_beta_interval_95_per_s: must hold "
                   "gauss_markov_beta_per_s (low <= value <= high)";
    }
    return {};
}

}  // namespace imuwb::calib
