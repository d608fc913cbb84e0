// SPDX-License-Identifier: GPL-3.0-or-later
#include "imuwb/io/truth_json.h"

#include <filesystem>
#include <nlohmann/json.hpp>

namespace imuwb::io {

namespace {
using Json = nlohmann::ordered_json;

Json vec(const Vec3& v) { return Json::array({v.x(), v.y(), v.z()}); }
Json mat(const Eigen::Matrix3d& m) {
    Json rows = Json::array();
    for (int r = 0; r < 3; ++r) rows.push_back(vec(m.row(r).transpose()));
    return rows;
}
}  // namespace

std::string formatTruthJson(const sim::SimulationSpec& spec, const sim::SensorModel& m) {
    Json j;
    j["schema"] = "imu-workbench-simulation-truth";
    j["schema_version"] = 1;
    j["scenario"] = spec.scenario;
    j["seed"] = spec.seed;
    j["rate_hz"] = spec.rate_hz;
    j["sensor_profile"] = m.profile;
    j["model"] =
        "acc: a_cal = T K (a_raw - b); gyro: w_raw = S w + b_0 + b_gm(t) + n; mag: m_cal = W (m_raw - b)";
    j["earth_field_ned_uT"] = vec(m.earth_field_ned_uT);
    j["gravity_mps2"] = m.gravity_mps2;
    j["quantisation_bits"] = m.quantisation_bits;
    j["accelerometer"] = {{"bias_mps2", vec(m.acc.bias_mps2)},
                          {"scale", vec(m.acc.scale)},
                          {"misalignment_rad", vec(m.acc.misalignment_rad)},
                          {"noise_mps2", m.acc.noise_mps2}};
    j["gyroscope"] = {{"scale", vec(m.gyro.scale)},
                      {"beta_per_s", vec(m.gyro.beta_per_s)},
                      {"turn_on_bias_radps", vec(m.gyro.turn_on_bias_radps)},
                      {"bias_sigma_radps", vec(m.gyro.bias_sigma_radps)},
                      {"initial_bias_radps", vec(m.gyro.initial_bias_radps)},
                      {"noise_density_radps_sqrthz", m.gyro.noise_density_radps_sqrthz}};
    j["magnetometer"] = {{"hard_iron_uT", vec(m.mag.hard_iron_uT)},
                         {"soft_iron", mat(m.mag.soft_iron)},
                         {"noise_uT", m.mag.noise_uT}};
    return j.dump(2) + "\n";
}

std::string truthPathFor(const std::string& session_path) {
    std::filesystem::path p(session_path);
    p.replace_extension(".truth.json");
    return p.string();
}

}  // namespace imuwb::io
