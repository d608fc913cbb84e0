// SPDX-License-Identifier: GPL-3.0-or-later
// The profile's gyro noise model as the EKF's process noise (ekf_gyro_noise.h).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "imuwb/calib/ekf_gyro_noise.h"
#include "imuwb/filter_factory.h"

using namespace imuwb;

TEST(EkfGyroNoise, WhiteNoiseIsTheRmsOfTheAxesAndBetaSigmaPerAxis) {
    calib::GyroNoiseCalibration n;
    n.white_noise_radps_sqrthz = Vec3(0.001, 0.002, 0.002);
    n.gm_beta_per_s = Vec3(1.0 / 200, 1.0 / 300, 1.0 / 400);
    n.gm_sigma_radps = Vec3(1e-3, 2e-3, 3e-3);
    n.bias_instability_radps = Vec3::Constant(5e-5);  // no place in the EKF's state model
    AttitudeEkfConfig c = defaultEkfConfig("paper");
    const auto set = calib::applyGyroNoiseModel(n, c);
    EXPECT_EQ(set.size(), 7u);
    EXPECT_DOUBLE_EQ(c.gyro_noise_density_radps_sqrthz, std::sqrt((1e-6 + 4e-6 + 4e-6) / 3.0));
    EXPECT_EQ(c.bias_beta_per_s, n.gm_beta_per_s);
    EXPECT_EQ(c.bias_sigma_radps, n.gm_sigma_radps);
}

TEST(EkfGyroNoise, UnusableTermsLeaveTheDefaults) {
    calib::GyroNoiseCalibration n;  // all zero
    n.gm_beta_per_s.x() = std::numeric_limits<double>::quiet_NaN();
    n.gm_beta_per_s.y() = 0.01;
    const AttitudeEkfConfig defaults = defaultEkfConfig("robust");
    AttitudeEkfConfig c = defaults;
    const auto set = calib::applyGyroNoiseModel(n, c);
    ASSERT_EQ(set.size(), 1u);
    EXPECT_EQ(set.front(), "bias_beta_y");
    EXPECT_EQ(c.gyro_noise_density_radps_sqrthz, defaults.gyro_noise_density_radps_sqrthz);
    EXPECT_EQ(c.bias_beta_per_s.x(), defaults.bias_beta_per_s.x());
    EXPECT_EQ(c.bias_beta_per_s.y(), 0.01);
}
