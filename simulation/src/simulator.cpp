// SPDX-License-Identifier: GPL-3.0-or-later
#include "imuwb/sim/simulator.h"

#include <cmath>
#include <random>
#include <sstream>
#include <stdexcept>

#include "imuwb/calib/board_rotation.h"
#include "imuwb/sim/trajectory.h"

namespace imuwb::sim {

namespace {

constexpr double kMaxGyroTurnOnBias_dps = 100.0;

// The reading of a sensor with full scale `range`: saturated there, then quantised to `bits`
// over [-range, range) (bits <= 0: not quantised).
Vec3 digitise(const Vec3& v, double range, int bits) {
    if (bits <= 0) return v.cwiseMax(-range).cwiseMin(range);
    const double step = 2.0 * range / std::ldexp(1.0, bits);
    Vec3 q;
    for (int i = 0; i < 3; ++i) {
        q(i) = std::clamp(std::round(v(i) / step) * step, -range, range - step);
    }
    return q;
}

std::string formatDouble(double v) {
    std::ostringstream s;
    s << v;
    return s.str();
}

}  // namespace

SimulatedSession simulate(const SimulationSpec& spec) {
    if (!(spec.rate_hz >= 1.0 && spec.rate_hz <= 1000.0))
        throw std::invalid_argument("rate must be within 1..1000 Hz, got " +
                                    formatDouble(spec.rate_hz));
    if (!(spec.duration_s >= 0.0) || spec.duration_s > 48.0 * 3600.0)
        throw std::invalid_argument("duration must be within 0..172800 s, got " +
                                    formatDouble(spec.duration_s));
    const auto trajectory = makeTrajectory(spec.scenario, spec.seed);
    SimulatedSession out;
    out.sensor = makeSensorModel(spec.sensor_profile, spec.seed);
    if (spec.quantise) out.sensor.quantisation_bits = 12;
    if (!spec.gyro_bias_wander) {
        out.sensor.gyro.bias_sigma_radps.setZero();
        out.sensor.gyro.initial_bias_radps.setZero();
    }
    if (const auto& b = spec.gyro_turn_on_bias_dps) {
        if (!(*b >= 0.0 && *b <= kMaxGyroTurnOnBias_dps))
            throw std::invalid_argument("gyro turn-on bias must be within 0..100 deg/s, got " +
                                        formatDouble(*b));
        out.sensor.gyro.turn_on_bias_radps = Vec3(1.0, -1.0, 1.0) * (*b * kRadPerDeg);
    }
    const SensorModel& m = out.sensor;

    const double duration =
        spec.duration_s > 0.0 ? spec.duration_s : trajectory->defaultDuration_s();
    const double dt = 1.0 / spec.rate_hz;
    const auto n = static_cast<std::size_t>(std::floor(duration * spec.rate_hz + 1e-9)) + 1;

    Session& s = out.session;
    s.setMetadata("rate_hz", formatDouble(spec.rate_hz));
    s.setMetadata("board", "simulated");
    s.setMetadata("truth", "the simulator's true attitude");
    s.setMetadata("frame", "earth NED, body FRD, Hamilton quaternion body to earth");
    s.setMetadata("source",
                  "simulator scenario=" + spec.scenario + " seed=" + std::to_string(spec.seed) +
                      " sensor=" + spec.sensor_profile + (spec.quantise ? " quantised=12bit" : "") +
                      (spec.gyro_turn_on_bias_dps
                           ? " gyro_bias_dps=" + formatDouble(*spec.gyro_turn_on_bias_dps)
                           : std::string()) +
                      (spec.board_rotation != "none" ? " board_rotation=" + spec.board_rotation
                                                     : std::string()));
    s.samples.resize(n);
    s.truth.resize(n);
    s.true_gyro_bias_radps.resize(n);

    std::mt19937_64 rng(spec.seed * 1000003ULL + 17);
    std::normal_distribution<double> normal(0.0, 1.0);
    auto noise = [&](double sigma) -> Vec3 {
        return Vec3(normal(rng), normal(rng), normal(rng)) * sigma;
    };

    std::optional<std::pair<double, double>> temperature = spec.temperature_C;
    if (!temperature && spec.scenario == "thermal-soak") temperature = std::pair{5.0, 55.0};
    if (temperature)
        for (const double t : {temperature->first, temperature->second})
            if (!(t >= -40.0 && t <= 125.0))
                throw std::invalid_argument("temperature must be within -40..125 deg C, got " +
                                            formatDouble(t));
    const Eigen::Matrix3d body_to_sensor =
        calib::parseBoardRotation(spec.board_rotation).sensor_to_body.transpose();
    const Eigen::Matrix3d acc_distortion = m.acc.correction().inverse();
    const Eigen::Matrix3d mag_distortion = m.mag.correction().inverse();
    const Eigen::Matrix3d gyro_distortion = m.gyro.correction().inverse();
    const Vec3 bias_decay = (-m.gyro.beta_per_s * dt).array().exp().matrix();
    // Exact discrete Gauss-Markov: b_{k+1} = e^{-beta dt} b_k + w, var(w) = sigma^2 (1 - e^{-2 beta
    // dt}).
    const Vec3 bias_step_sigma =
        (m.gyro.bias_sigma_radps.cwiseAbs2().cwiseProduct(Vec3::Ones() - bias_decay.cwiseAbs2()))
            .cwiseSqrt();
    const double gyro_sigma = m.gyro.noise_density_radps_sqrthz * std::sqrt(spec.rate_hz);
    Vec3 bias = m.gyro.initial_bias_radps;

    Quat previous_attitude = trajectory->at(-dt).attitude;
    for (std::size_t k = 0; k < n; ++k) {
        const double t = static_cast<double>(k) * dt;
        const MotionState ms = trajectory->at(t);
        // The gyro reports the mean rate over the interval that ends at the sample (a sensor
        // whose output filter integrates over the sample period): the rotation from q_{k-1} to
        // q_k divided by dt. The filters' zero-order hold then reproduces the truth exactly.
        const Eigen::AngleAxisd step(previous_attitude.conjugate() * ms.attitude);
        previous_attitude = ms.attitude;
        const Vec3 mean_rate = step.axis() * (step.angle() / dt);
        ImuSample& smp = s.samples[k];
        smp.t_s = t;
        const Vec3 f = ms.specific_force_mps2 * (m.gravity_mps2 / kStandardGravity_mps2);
        smp.acc_mps2 = acc_distortion * f + m.acc.bias_mps2 + noise(m.acc.noise_mps2);
        const Vec3 total_bias = m.gyro.turn_on_bias_radps + bias;
        smp.gyro_radps = gyro_distortion * mean_rate + total_bias + noise(gyro_sigma);
        const Vec3 field_body = ms.attitude.conjugate() * m.earth_field_ned_uT;
        smp.mag_uT = mag_distortion * field_body + m.mag.hard_iron_uT + noise(m.mag.noise_uT);
        if (temperature) {
            const double x = (1.0 - std::exp(-3.0 * t / duration)) / (1.0 - std::exp(-3.0));
            smp.temp_C = temperature->first + (temperature->second - temperature->first) * x;
            smp.acc_mps2 += m.thermal.accelerometerBias(smp.temp_C);
            smp.gyro_radps += m.thermal.gyroBias(smp.temp_C);
        }
        smp.acc_mps2 = body_to_sensor * smp.acc_mps2;
        smp.gyro_radps = body_to_sensor * smp.gyro_radps;
        smp.mag_uT = body_to_sensor * smp.mag_uT;
        smp.acc_mps2 = digitise(smp.acc_mps2, m.acc_range_mps2, m.quantisation_bits);
        smp.gyro_radps = digitise(smp.gyro_radps, m.gyro_range_radps, m.quantisation_bits);
        smp.mag_uT = digitise(smp.mag_uT, m.mag_range_uT, m.quantisation_bits);
        s.truth[k] = ms.attitude;
        s.true_gyro_bias_radps[k] = total_bias;
        if (temperature) s.true_gyro_bias_radps[k] += m.thermal.gyroBias(smp.temp_C);
        for (int i = 0; i < 3; ++i)
            bias(i) = bias_decay(i) * bias(i) + bias_step_sigma(i) * normal(rng);
    }
    return out;
}

}  // namespace imuwb::sim
