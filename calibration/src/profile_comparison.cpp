// SPDX-License-Identifier: GPL-3.0-or-later
#include "imuwb/calib/profile_comparison.h"

#include <cmath>
#include <numbers>

namespace imuwb::calib {

namespace {

constexpr double kDegPerRad = 180.0 / std::numbers::pi;

template <class V>
double maxRelativePct(const V& a, const V& b) {
    return 100.0 * ((a - b).cwiseAbs().array() / b.cwiseAbs().array().max(1e-300)).maxCoeff();
}

template <class V>
double maxAbs(const V& a, const V& b) {
    return (a - b).cwiseAbs().maxCoeff();
}

Eigen::Matrix3d unitDeterminant(const Eigen::Matrix3d& w) { return w / std::cbrt(w.determinant()); }

}  // namespace

HeadingError magnetometerHeadingError(const MagnetometerCalibration& a,
                                      const MagnetometerCalibration& b,
                                      const HeadingCheckOptions& o) {
    const Vec3 field_ned = b.field_norm_uT * Vec3(std::cos(o.dip_rad), 0.0, std::sin(o.dip_rad));
    const Eigen::Matrix3d to_raw = b.correctionMatrix().inverse();
    const Eigen::Matrix3d a_correction = a.correctionMatrix();
    HeadingError out;
    double sum = 0.0;
    const int steps = static_cast<int>(std::round(o.max_tilt_rad / o.grid_step_rad));
    const int yaw_steps = static_cast<int>(std::round(2.0 * std::numbers::pi / o.grid_step_rad));
    for (int i = -steps; i <= steps; ++i)
        for (int j = -steps; j <= steps; ++j) {
            const double roll = i * o.grid_step_rad, pitch = j * o.grid_step_rad;
            for (int k = 0; k < yaw_steps; ++k) {
                const Quat q = quatFromEuler({roll, pitch, k * o.grid_step_rad});
                const Vec3 down = q.conjugate() * Vec3::UnitZ();
                if (std::acos(std::clamp(down.z(), -1.0, 1.0)) > o.max_tilt_rad + 1e-9) continue;
                const Vec3 truth = q.conjugate() * field_ned;
                const Vec3 raw = to_raw * truth + b.hard_iron_uT;
                const Vec3 calibrated = a_correction * (raw - a.hard_iron_uT);
                auto horizontal = [&](const Vec3& v) -> Vec3 { return v - v.dot(down) * down; };
                const Vec3 ht = horizontal(truth), hc = horizontal(calibrated);
                const double e = std::atan2(ht.cross(hc).dot(down), ht.dot(hc));
                sum += e * e;
                out.max_rad = std::max(out.max_rad, std::abs(e));
                ++out.attitudes;
            }
        }
    out.rms_rad = out.attitudes ? std::sqrt(sum / static_cast<double>(out.attitudes)) : 0.0;
    return out;
}

ProfileComparison compareProfiles(const CalibrationProfile& a, const CalibrationProfile& b,
                                  const HeadingCheckOptions& heading) {
    ProfileComparison c;
    if (a.magnetometer && b.magnetometer) {
        const MagnetometerCalibration &ma = *a.magnetometer, &mb = *b.magnetometer;
        c.mag_hard_iron_err_pct_field =
            100.0 * (ma.hard_iron_uT - mb.hard_iron_uT).norm() / mb.field_norm_uT;
        c.mag_soft_iron_max_err_pct =
            100.0 * maxAbs(unitDeterminant(ma.soft_iron), unitDeterminant(mb.soft_iron));
        // The norm that goes with W at det W = 1.
        const double norm_a = ma.field_norm_uT / std::cbrt(ma.soft_iron.determinant());
        const double norm_b = mb.field_norm_uT / std::cbrt(mb.soft_iron.determinant());
        c.mag_field_norm_err_pct = 100.0 * std::abs(norm_a - norm_b) / norm_b;
        const Eigen::AngleAxisd d(
            Eigen::Matrix3d(magnetometerAlignment(ma.alignment_rad) *
                            magnetometerAlignment(mb.alignment_rad).transpose()));
        c.mag_alignment_err_deg = std::abs(d.angle()) * kDegPerRad;
        const HeadingError h = magnetometerHeadingError(ma, mb, heading);
        c.mag_heading_err_rms_deg = h.rms_rad * kDegPerRad;
        c.mag_heading_err_max_deg = h.max_rad * kDegPerRad;
    }
    if (a.accelerometer && b.accelerometer) {
        const AccelerometerCalibration &aa = *a.accelerometer, &ab = *b.accelerometer;
        c.accel_bias_max_err_mg =
            maxAbs(aa.bias_mps2, ab.bias_mps2) / (kStandardGravity_mps2 / 1000.0);
        c.accel_scale_max_err_pct = maxRelativePct(aa.scale, ab.scale);
        c.accel_misalignment_max_err_deg =
            maxAbs(aa.misalignment_rad, ab.misalignment_rad) * kDegPerRad;
    }
    if (a.gyroscope && b.gyroscope) {
        const GyroCalibration &ga = *a.gyroscope, &gb = *b.gyroscope;
        c.gyro_bias_max_err_dps = maxAbs(ga.bias_radps, gb.bias_radps) * kDegPerRad;
        c.gyro_scale_max_err_pct = maxRelativePct(ga.scale, gb.scale);
        c.gyro_misalignment_max_err_deg =
            maxAbs(ga.misalignment_rad, gb.misalignment_rad) * kDegPerRad;
    }
    if (a.gyroscope_noise && b.gyroscope_noise) {
        const GyroNoiseCalibration &na = *a.gyroscope_noise, &nb = *b.gyroscope_noise;
        c.gyro_white_noise_max_err_pct =
            maxRelativePct(na.white_noise_radps_sqrthz, nb.white_noise_radps_sqrthz);
        c.gyro_gm_sigma_max_err_pct = maxRelativePct(na.gm_sigma_radps, nb.gm_sigma_radps);
        c.gyro_beta_max_err_pct = maxRelativePct(na.gm_beta_per_s, nb.gm_beta_per_s);
    }
    return c;
}

}  // namespace imuwb::calib
