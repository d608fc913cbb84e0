// SPDX-License-Identifier: GPL-3.0-or-later
#include "imuwb/filter_factory.h"

#include <stdexcept>

#include "imuwb/gyro_integrator.h"

namespace imuwb {

std::vector<std::string> filterNames() { return {"paper", "paper-naive", "robust", "gyro"}; }

bool isEkfFilter(const std::string& name) {
    return name == "paper" || name == "paper-naive" || name == "robust";
}

namespace {
std::string knownNames() {
    std::string s;
    for (const auto& n : filterNames()) s += (s.empty() ? "" : ", ") + n;
    return s;
}
}  // namespace

AttitudeEkfConfig defaultEkfConfig(const std::string& name) {
    // The paper's filter is AttitudeEkfConfig's defaults: a small base R that the
    // kinetic-acceleration term inflates (they give the paper's experiment 2 result,
    // docs/estimator.md). The others change only what differs.
    AttitudeEkfConfig c;
    c.name = name;
    if (name == "paper") return c;
    if (name == "paper-naive") {
        // The comparison case: R fixed whatever the accelerometer sees.
        c.kinetic.enabled = false;
        c.trust.vibration_noise = false;
        c.trust.magnetic_disturbance_noise = false;
        c.trust.doubted_teaches_no_bias = false;
        c.trust.sustained_window_s = 0.0;
        c.mag_delay.estimate = false;
        return c;
    }
    if (name == "robust") {
        // One parameter set for every data set (docs/estimator.md, "How the robust defaults
        // were chosen": leave-one-trial-out cross-validation over all development data,
        // bench/robust_cross_validation.cpp). Each value has a physical meaning.
        c.gyro_noise_density_radps_sqrthz = 0.004;  // covers timing errors too
        c.gyro_rate_noise_per_sqrthz = 0.005;       // scale-factor and misalignment errors
        // When nothing measures the bias (an accelerometer doubted for a whole flight), its
        // estimate decays as exp(-beta t); a turn-on bias does not decay (it is constant per
        // power-up), so the correlation time is long against any flight on the gyro alone: 2000
        // s. sigma keeps the drift: the random walk's strength 2 beta sigma^2 = 3.8e-10
        // rad^2/s^3 (0.015 deg/s over 380 s) is the one of the 380 s correlation time before.
        c.bias_beta_per_s = Vec3::Constant(0.0005);
        c.bias_sigma_radps = Vec3::Constant(6.2e-4);
        c.initial_bias_sigma_radps = 0.005;
        c.acc_noise_mps2 = 1.5;
        // The paper's kinetic-acceleration noise is left to the sustained-acceleration level
        // (AccelerometerTrust), which sees the tilt-relevant part of the kinetic acceleration
        // (the innovation) instead of the norm's.
        c.kinetic.enabled = false;
        RobustExtensions& r = c.robust;
        r.mag_heading_only = true;
        r.heading_noise_rad = 1.2;
        r.mag_disturbance_gate = true;
        r.mag_norm_tolerance = 0.5;
        r.mag_dip_tolerance_rad = 0.034;
        r.rest_bias_update = true;
        r.rest_gyro_threshold_radps = 0.0225;
        r.rest_acc_threshold_mps2 = 1.35;
        r.rest_bias_noise_radps = 0.002;
        r.gyro_saturation_guard = true;
        r.acc_gate = false;
        r.acc_inertial_lowpass_s = 1.5;
        // With the magnetometer on the gyro's time (MagnetometerDelay) the accelerometer's
        // full gain does better than its tilt-only projection: every leave-one-trial-out fold
        // chose it (docs/estimator.md, loss -0.613 against -0.577).
        r.acc_tilt_only = false;
        // The gyro's scale, learned from the field while the board turns (GyroScale, with its
        // physical defaults; cross-validated, the folds chose a prior of 3.0-4.1 % and a
        // vibration limit of 0.35-0.88 m/s^2: docs/estimator.md, "The gyro's scale").
        c.gyro_scale.estimate = true;
        return c;
    }
    throw std::invalid_argument("'" + name + "' is not an EKF filter (EKF filters: paper, " +
                                "paper-naive, robust)");
}

std::unique_ptr<AttitudeFilter> makeFilter(const AttitudeEkfConfig& config) {
    return std::make_unique<AttitudeEkf>(config);
}

std::unique_ptr<AttitudeFilter> makeFilter(const std::string& name) {
    if (name == "gyro") return std::make_unique<GyroIntegrator>();
    if (isEkfFilter(name)) return makeFilter(defaultEkfConfig(name));
    throw std::invalid_argument("unknown filter '" + name + "' (known: " + knownNames() + ")");
}

}  // namespace imuwb
