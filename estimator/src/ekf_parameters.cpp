// SPDX-License-Identifier: GPL-3.0-or-later
#include "imuwb/ekf_parameters.h"

#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace imuwb {

namespace {
// NAME, UNIT, DESC, the config field, and the valid range [MIN, MAX] (a switch: 0 or 1).
#define IMUWB_PARAM(NAME, UNIT, DESC, FIELD, MIN, MAX)                                            \
    EkfParameter {                                                                                \
        NAME, UNIT, DESC, [](const AttitudeEkfConfig& c) { return double(c.FIELD); },             \
            [](AttitudeEkfConfig& c, double v) { c.FIELD = static_cast<decltype(+c.FIELD)>(v); }, \
            MIN, MAX                                                                              \
    }
}  // namespace

const std::vector<EkfParameter>& ekfParameters() {
    static const std::vector<EkfParameter> params = {
        IMUWB_PARAM("gyro_noise_density", "rad/s/sqrt(Hz)", "white noise of the rate input",
                    gyro_noise_density_radps_sqrthz, 1e-6, 1.0),
        IMUWB_PARAM("bias_beta_x", "1/s", "Gauss-Markov inverse time constant, X",
                    bias_beta_per_s.x(), 0.0, 10.0),
        IMUWB_PARAM("bias_beta_y", "1/s", "Gauss-Markov inverse time constant, Y",
                    bias_beta_per_s.y(), 0.0, 10.0),
        IMUWB_PARAM("bias_beta_z", "1/s", "Gauss-Markov inverse time constant, Z",
                    bias_beta_per_s.z(), 0.0, 10.0),
        IMUWB_PARAM("bias_sigma_x", "rad/s", "stationary bias std, X", bias_sigma_radps.x(), 0.0,
                    1.0),
        IMUWB_PARAM("bias_sigma_y", "rad/s", "stationary bias std, Y", bias_sigma_radps.y(), 0.0,
                    1.0),
        IMUWB_PARAM("bias_sigma_z", "rad/s", "stationary bias std, Z", bias_sigma_radps.z(), 0.0,
                    1.0),
        IMUWB_PARAM("acc_noise", "m/s^2", "accelerometer std per axis at 100 Hz", acc_noise_mps2,
                    1e-4, 100.0),
        IMUWB_PARAM("mag_noise", "uT", "magnetometer std per axis at 100 Hz", mag_noise_uT, 1e-3,
                    1e4),
        IMUWB_PARAM("estimate_mag_delay", "0/1",
                    "estimate the magnetometer's delay behind the gyro from its readings",
                    mag_delay.estimate, 0.0, 1.0),
        IMUWB_PARAM("mag_delay", "s", "the magnetometer's delay behind the gyro (the prior)",
                    mag_delay.prior_s, -0.1, 0.1),
        IMUWB_PARAM("mag_delay_sigma", "s", "how far the delay plausibly is from mag_delay",
                    mag_delay.prior_sigma_s, 1e-4, 0.1),
        IMUWB_PARAM("mag_delay_window", "s", "window of the magnetometer delay's estimate",
                    mag_delay.window_s, 0.05, 10.0),
        IMUWB_PARAM("estimate_gyro_scale", "0/1",
                    "estimate the gyro's scale per axis from the magnetometer's readings",
                    gyro_scale.estimate, 0.0, 1.0),
        IMUWB_PARAM("gyro_scale_sigma", "-", "how far from 1 the gyro's scale plausibly is",
                    gyro_scale.prior_sigma, 1e-4, 0.1),
        IMUWB_PARAM("gyro_scale_vibration_limit", "m/s^2",
                    "accelerometer vibration above which the field is no evidence of the scale",
                    gyro_scale.max_vibration_mps2, 0.0, 100.0),
        IMUWB_PARAM("kinetic_norm_gain", "-", "R growth per m/s^2 of ||f|-g|", kinetic.norm_gain,
                    0.0, 1000.0),
        IMUWB_PARAM("kinetic_jerk_gain", "s", "R growth per m/s^3 of |df/dt|", kinetic.jerk_gain_s,
                    0.0, 10.0),
        IMUWB_PARAM("kinetic_memory", "s", "decay time of the kinetic peak holds", kinetic.memory_s,
                    1e-3, 1000.0),
        IMUWB_PARAM("kinetic_lowpass", "s", "low-pass time constant before the kinetic measures",
                    kinetic.lowpass_s, 0.0, 100.0),
        IMUWB_PARAM("heading_noise", "rad", "heading measurement std at 100 Hz",
                    robust.heading_noise_rad, 1e-4, 100.0),
        IMUWB_PARAM("mag_norm_tolerance", "-",
                    "relative field-norm change that gates the magnetometer",
                    robust.mag_norm_tolerance, 0.0, 10.0),
        IMUWB_PARAM("mag_dip_tolerance", "rad", "dip change that gates the magnetometer",
                    robust.mag_dip_tolerance_rad, 0.0, 1.5707963267948966),
        IMUWB_PARAM("mag_new_reference_after", "s", "steady disturbance that becomes the reference",
                    robust.mag_new_reference_after_s, 0.0, 1e4),
        IMUWB_PARAM("mag_min_undisturbed", "s", "undisturbed time before the field is used again",
                    robust.mag_min_undisturbed_s, 0.0, 100.0),
        IMUWB_PARAM("rest_gyro_threshold", "rad/s", "rate below which the board may be at rest",
                    robust.rest_gyro_threshold_radps, 0.0, 1.0),
        IMUWB_PARAM("rest_acc_threshold", "m/s^2", "accelerometer steadiness for rest",
                    robust.rest_acc_threshold_mps2, 0.0, 20.0),
        IMUWB_PARAM("rest_time", "s", "steady time before the rest bias update", robust.rest_time_s,
                    1e-3, 100.0),
        IMUWB_PARAM("rest_bias_noise", "rad/s",
                    "std of a gyro reading as a bias measurement at 100 Hz",
                    robust.rest_bias_noise_radps, 1e-6, 1.0),
        IMUWB_PARAM("acc_gate", "m/s^2", "||f|-g| beyond which the accelerometer is skipped",
                    robust.acc_gate_mps2, 0.0, 200.0),
        IMUWB_PARAM("kinetic_enabled", "0/1", "kinetic acceleration as measurement noise",
                    kinetic.enabled, 0.0, 1.0),
        IMUWB_PARAM("mag_heading_only", "0/1", "magnetometer corrects heading only",
                    robust.mag_heading_only, 0.0, 1.0),
        IMUWB_PARAM("mag_disturbance_gate", "0/1", "gate a disturbed magnetometer",
                    robust.mag_disturbance_gate, 0.0, 1.0),
        IMUWB_PARAM("rest_bias_update", "0/1", "gyro reading measures the bias at rest",
                    robust.rest_bias_update, 0.0, 1.0),
        IMUWB_PARAM("gyro_saturation_guard", "0/1", "inflate the attitude covariance at saturation",
                    robust.gyro_saturation_guard, 0.0, 1.0),
        IMUWB_PARAM("acc_gate_enabled", "0/1", "skip the accelerometer beyond acc_gate",
                    robust.acc_gate, 0.0, 1.0),
        IMUWB_PARAM("acc_inertial_lowpass", "s",
                    "accelerometer low-pass in a strapdown frame (0 = off)",
                    robust.acc_inertial_lowpass_s, 0.0, 100.0),
        IMUWB_PARAM("acc_tilt_only", "0/1", "accelerometer corrects tilt only",
                    robust.acc_tilt_only, 0.0, 1.0),
        IMUWB_PARAM("gyro_rate_noise", "1/sqrt(Hz)",
                    "rate-proportional gyro noise (scale and misalignment errors)",
                    gyro_rate_noise_per_sqrthz, 0.0, 1.0),
        IMUWB_PARAM("vibration_noise", "0/1", "measured vibration variance added to R",
                    trust.vibration_noise, 0.0, 1.0),
        IMUWB_PARAM("magnetic_disturbance_noise", "0/1",
                    "the field's norm and dip departures added to the magnetometer's R",
                    trust.magnetic_disturbance_noise, 0.0, 1.0),
        IMUWB_PARAM("clipping_holdoff", "s", "accelerometer unused after a sample at its range",
                    trust.clipping_holdoff_s, 0.0, 60.0),
        IMUWB_PARAM("sustained_window", "s", "window of the sustained-acceleration level (0 = off)",
                    trust.sustained_window_s, 0.0, 600.0),
        IMUWB_PARAM("gravity_direction_accuracy", "rad",
                    "accuracy of the averaged force as gravity's direction",
                    trust.gravity_direction_accuracy_rad, 1e-4, 1.0),
        IMUWB_PARAM("max_sustained_inflation", "-",
                    "bound on the factor the sustained levels multiply a sensor's std by",
                    trust.max_sustained_inflation, 1.0, 1e6),
        IMUWB_PARAM("field_direction_accuracy", "rad",
                    "field direction accuracy of the sustained-innovation level (0 = off)",
                    trust.field_direction_accuracy_rad, 0.0, 3.2),
        IMUWB_PARAM("doubted_teaches_no_bias", "0/1",
                    "a doubted accelerometer teaches no gyro bias", trust.doubted_teaches_no_bias,
                    0.0, 1.0),
        IMUWB_PARAM("learn_duration", "s", "start-up time over which the earth field is learned",
                    learn_duration_s, 0.0, 60.0),
        IMUWB_PARAM("initial_attitude_sigma", "rad", "initial attitude std",
                    initial_attitude_sigma_rad, 1e-4, 3.141592653589793),
        IMUWB_PARAM("initial_bias_sigma", "rad/s", "initial bias std", initial_bias_sigma_radps,
                    1e-6, 1.0),
    };
    return params;
}

#undef IMUWB_PARAM

bool isSwitch(const EkfParameter& p) { return std::string(p.unit) == "0/1"; }

void checkEkfParameter(const EkfParameter& p, double value) {
    char range[160];
    if (isSwitch(p)) {
        if (value == 0.0 || value == 1.0) return;
        std::snprintf(range, sizeof range, "parameter %s: %g is not 0 (off) or 1 (on)", p.name,
                      value);
        throw std::invalid_argument(range);
    }
    if (value >= p.min && value <= p.max) return;
    std::snprintf(range, sizeof range, "parameter %s: %g %s is outside its range %g .. %g %s",
                  p.name, value, p.unit, p.min, p.max, p.unit);
    throw std::invalid_argument(range);
}

void setEkfParameter(AttitudeEkfConfig& config, const std::string& assignment) {
    const std::size_t eq = assignment.find('=');
    if (eq == std::string::npos)
        throw std::invalid_argument("parameter '" + assignment + "' must read name=value");
    const std::string name = assignment.substr(0, eq), text = assignment.substr(eq + 1);
    for (const EkfParameter& p : ekfParameters()) {
        if (name != p.name) continue;
        std::size_t used = 0;
        double v = 0.0;
        try {
            v = std::stod(text, &used);
        } catch (const std::exception&) {
            used = 0;
        }
        if (used != text.size() || !std::isfinite(v))
            throw std::invalid_argument("parameter " + name + ": '" + text + "' is not a number");
        checkEkfParameter(p, v);
        p.set(config, v);
        return;
    }
    throw std::invalid_argument("unknown EKF parameter '" + name + "'");
}

}  // namespace imuwb
