// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// NAME.truth.json beside a simulated session: the exact sensor error model the simulator used
// (sensor_model.h), as a calibration profile (calibration_json.h: the corrections that undo
// it, sigma 0) plus a "simulation" section with what a profile does not hold (noise, the gyro's
// Gauss-Markov drift, the scenario). A fit can be compared with it directly. The gyro's bias
// drifts; the profile's is its mean over the session (what a fit from the session estimates;
// with --temperature it holds the mean thermal bias too), the simulation section's the turn-on
// and initial one.

#include <string>

#include "imuwb/calib/calibration_profile.h"
#include "imuwb/sim/simulator.h"

namespace imuwb::io {

calib::CalibrationProfile truthProfile(const sim::SimulationSpec& spec,
                                       const sim::SensorModel& model, const Session& session);
std::string formatTruthJson(const sim::SimulationSpec& spec, const sim::SensorModel& model,
                            const Session& session);
// The truth file's path for a session path: NAME.csv -> NAME.truth.json.
std::string truthPathFor(const std::string& session_path);

}  // namespace imuwb::io
