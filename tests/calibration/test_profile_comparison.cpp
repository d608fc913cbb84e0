// SPDX-License-Identifier: GPL-3.0-or-later
#include <gtest/gtest.h>

#include <numbers>

#include "imuwb/calib/profile_comparison.h"

using namespace imuwb;
using namespace imuwb::calib;

namespace {

CalibrationProfile reference() {
    CalibrationProfile p;
    MagnetometerCalibration m;
    m.hard_iron_uT = Vec3(40.0, -10.0, 5.0);
    m.soft_iron << 1.1, 0.05, 0.0, 0.05, 0.95, 0.02, 0.0, 0.02, 1.0;
    m.field_norm_uT = 50.0;
    p.magnetometer = m;
    AccelerometerCalibration a;
    a.bias_mps2 = Vec3(0.1, -0.2, 0.3);
    a.scale = Vec3(1.01, 0.99, 1.02);
    p.accelerometer = a;
    GyroNoiseCalibration n;
    n.white_noise_radps_sqrthz = Vec3::Constant(1.7e-4);
    n.gm_beta_per_s = Vec3(0.005, 0.004, 0.0025);
    n.gm_sigma_radps = Vec3::Constant(3.5e-4);
    p.gyroscope_noise = n;
    return p;
}

}  // namespace

TEST(ProfileComparison, IdenticalProfilesDifferByNothing) {
    const ProfileComparison c = compareProfiles(reference(), reference());
    ASSERT_TRUE(c.mag_hard_iron_err_pct_field && c.accel_bias_max_err_mg &&
                c.gyro_beta_max_err_pct);
    EXPECT_NEAR(*c.mag_hard_iron_err_pct_field, 0.0, 1e-12);
    EXPECT_NEAR(*c.mag_soft_iron_max_err_pct, 0.0, 1e-12);
    EXPECT_NEAR(*c.mag_heading_err_rms_deg, 0.0, 1e-9);
    EXPECT_NEAR(*c.accel_bias_max_err_mg, 0.0, 1e-12);
    EXPECT_NEAR(*c.gyro_beta_max_err_pct, 0.0, 1e-12);
    EXPECT_FALSE(c.gyro_scale_max_err_pct);  // neither profile has a gyroscope section
}

TEST(ProfileComparison, ReportsInUserUnits) {
    CalibrationProfile a = reference();
    a.magnetometer->hard_iron_uT.x() += 0.5;      // 1 % of 50 uT
    a.accelerometer->bias_mps2.y() += 0.0098066;  // 1 mg
    a.accelerometer->scale.z() *= 1.001;          // 0.1 %
    a.gyroscope_noise->gm_beta_per_s.z() *= 1.2;  // 20 %
    a.magnetometer->soft_iron *= 2.0;             // same shape: no soft-iron difference
    a.magnetometer->field_norm_uT *= 2.0;
    const ProfileComparison c = compareProfiles(a, reference());
    EXPECT_NEAR(*c.mag_hard_iron_err_pct_field, 1.0, 1e-9);
    EXPECT_NEAR(*c.mag_soft_iron_max_err_pct, 0.0, 1e-9);
    EXPECT_NEAR(*c.mag_field_norm_err_pct, 0.0, 1e-9);
    EXPECT_NEAR(*c.accel_bias_max_err_mg, 1.0, 1e-4);
    EXPECT_NEAR(*c.accel_scale_max_err_pct, 0.1, 1e-9);
    EXPECT_NEAR(*c.gyro_beta_max_err_pct, 20.0, 1e-9);
    EXPECT_GT(*c.mag_heading_err_rms_deg, 0.1);  // a hard-iron error turns the heading
}
