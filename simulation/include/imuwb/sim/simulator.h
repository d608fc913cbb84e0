// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Makes a session with truth from a trajectory and a sensor model, deterministically from a
// seed.

#include <optional>
#include <string>

#include "imuwb/imu_sample.h"
#include "imuwb/sim/sensor_model.h"

namespace imuwb::sim {

struct SimulationSpec {
    std::string scenario = "tumble";
    double rate_hz = 100.0;   // 1 .. 1000 Hz
    double duration_s = 0.0;  // 0: the scenario's default
    unsigned long seed = 1;
    std::string sensor_profile = "calibrated";
    bool quantise = false;  // 12-bit quantisation
    // Replaces the profile's gyro turn-on bias b_0 by this magnitude on every axis, signs
    // (+, -, +) [deg/s], 0 .. 100: cheap MEMS gyros turn on with up to +-20 deg/s (MPU-6050
    // data sheet, ZRO tolerance).
    std::optional<double> gyro_turn_on_bias_dps;
    // How the simulated sensor sits on its board (board_rotation.h): its readings are the
    // body's turned by R^T, as a real board's sensor mounted so would read them.
    std::string board_rotation = "none";
    // The board's temperature [deg C] warming from the first to the second value over the
    // session, as a soak does (T = a + (b - a) (1 - e^(-3 t / D)) / (1 - e^-3)); each within
    // -40..125 deg C. Unset: no temperature, except "thermal-soak" (5 to 55 deg C).
    std::optional<std::pair<double, double>> temperature_C;
    // false: the gyro bias's Gauss-Markov wander held at zero (the turn-on and thermal parts
    // stay), to tell what a fit gets wrong from what the wander hides.
    bool gyro_bias_wander = true;
};

struct SimulatedSession {
    Session session;     // samples, truth, true gyro bias, metadata
    SensorModel sensor;  // the exact error model used
};

// Throws std::invalid_argument for an unknown scenario or profile, or a rate or duration out
// of range.
SimulatedSession simulate(const SimulationSpec& spec);

}  // namespace imuwb::sim
