// SPDX-License-Identifier: GPL-3.0-or-later
#include "imuwb/io/truth_json.h"

#include <filesystem>

#include "imuwb/io/calibration_json.h"

namespace imuwb::io {

namespace {
using Json = nlohmann::ordered_json;
Json vec(const Vec3& v) { return Json::array({v.x(), v.y(), v.z()}); }
}  // namespace

calib::CalibrationProfile truthProfile(const sim::SimulationSpec& spec, const sim::SensorModel& m,
                                       const Session& session) {
    calib::CalibrationProfile p;
    p.board = "simulated";
    p.board_rotation = calib::parseBoardRotation(spec.board_rotation);
    p.created_utc = utcNowIso8601();
    p.source.file = "simulator scenario=" + spec.scenario + " seed=" + std::to_string(spec.seed);
    p.source.samples = session.samples.size();
    if (!session.samples.empty()) {
        p.source.t_begin_s = session.samples.front().t_s;
        p.source.t_end_s = session.samples.back().t_s;
    }
    calib::MagnetometerCalibration mag;
    mag.hard_iron_uT = m.mag.hard_iron_uT;
    mag.soft_iron = m.mag.soft_iron;
    mag.field_norm_uT = m.earth_field_ned_uT.norm();
    mag.alignment_rad = m.mag.alignment_rad;
    p.magnetometer = mag;
    calib::AccelerometerCalibration acc;
    acc.bias_mps2 = m.acc.bias_mps2;
    acc.scale = m.acc.scale;
    acc.misalignment_rad = m.acc.misalignment_rad;
    p.accelerometer = acc;
    calib::GyroCalibration gyro;
    // The bias drifts (a Gauss-Markov process): a calibration from the session estimates its
    // mean over the session, so that is the truth it is compared with. The bias at t = 0 was
    // used before, and compare showed the drift as a 0.016 deg/s error (a new user's walk). The
    // simulation section keeps the turn-on and the initial bias.
    gyro.bias_radps = m.gyro.turn_on_bias_radps + m.gyro.initial_bias_radps;
    if (!session.true_gyro_bias_radps.empty()) {
        Vec3 sum = Vec3::Zero();
        for (const Vec3& b : session.true_gyro_bias_radps) sum += b;
        gyro.bias_radps = sum / static_cast<double>(session.true_gyro_bias_radps.size());
    }
    gyro.scale = m.gyro.scale;
    gyro.misalignment_rad = m.gyro.misalignment_rad;
    p.gyroscope = gyro;
    calib::GyroNoiseCalibration noise;
    noise.white_noise_radps_sqrthz = Vec3::Constant(m.gyro.noise_density_radps_sqrthz);
    noise.gm_sigma_radps = m.gyro.bias_sigma_radps;
    noise.gm_beta_per_s = m.gyro.beta_per_s;
    p.gyroscope_noise = noise;
    return p;
}

std::string formatTruthJson(const sim::SimulationSpec& spec, const sim::SensorModel& m,
                            const Session& session) {
    Json j = calibrationToJson(truthProfile(spec, m, session));
    j["simulation"] = {{"scenario", spec.scenario},
                       {"seed", spec.seed},
                       {"rate_hz", spec.rate_hz},
                       {"sensor_profile", m.profile},
                       {"earth_field_ned_uT", vec(m.earth_field_ned_uT)},
                       {"gravity_mps2", m.gravity_mps2},
                       {"quantisation_bits", m.quantisation_bits},
                       {"accelerometer_noise_mps2", m.acc.noise_mps2},
                       {"magnetometer_noise_uT", m.mag.noise_uT},
                       {"gyro_noise_density_radps_sqrthz", m.gyro.noise_density_radps_sqrthz},
                       {"gyro_turn_on_bias_radps", vec(m.gyro.turn_on_bias_radps)},
                       {"gyro_gauss_markov",
                        {{"model", "db/dt = -beta b + w, stationary std sigma"},
                         {"beta_per_s", vec(m.gyro.beta_per_s)},
                         {"sigma_radps", vec(m.gyro.bias_sigma_radps)},
                         {"initial_radps", vec(m.gyro.initial_bias_radps)}}}};
    return j.dump(2) + "\n";
}

std::string truthPathFor(const std::string& session_path) {
    std::filesystem::path p(session_path);
    p.replace_extension(".truth.json");
    return p.string();
}

}  // namespace imuwb::io
