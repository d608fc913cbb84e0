// SPDX-License-Identifier: GPL-3.0-or-later
#include "imuwb/calib/ekf_gyro_noise.h"

#include <cmath>

namespace imuwb::calib {

std::vector<std::string> applyGyroNoiseModel(const GyroNoiseCalibration& noise,
                                             AttitudeEkfConfig& config) {
    // Copies of named strings, not literals: GCC 12's LTO warns falsely on push_back("...").
    static const std::string kWhite = "gyro_noise_density";
    static const std::string kBeta[3] = {"bias_beta_x", "bias_beta_y", "bias_beta_z"};
    static const std::string kSigma[3] = {"bias_sigma_x", "bias_sigma_y", "bias_sigma_z"};
    std::vector<std::string> set;
    auto usable = [](double v) { return std::isfinite(v) && v > 0.0; };
    const Vec3& n = noise.white_noise_radps_sqrthz;
    if (usable(n.x()) && usable(n.y()) && usable(n.z())) {
        config.gyro_noise_density_radps_sqrthz = std::sqrt(n.squaredNorm() / 3.0);
        set.push_back(kWhite);
    }
    for (int i = 0; i < 3; ++i) {
        if (usable(noise.gm_beta_per_s(i))) {
            config.bias_beta_per_s(i) = noise.gm_beta_per_s(i);
            set.push_back(kBeta[i]);
        }
        if (usable(noise.gm_sigma_radps(i))) {
            config.bias_sigma_radps(i) = noise.gm_sigma_radps(i);
            set.push_back(kSigma[i]);
        }
    }
    return set;
}

}  // namespace imuwb::calib
