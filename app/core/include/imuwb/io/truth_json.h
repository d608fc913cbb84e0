// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// NAME.truth.json beside a simulated session: the exact sensor error model the simulator used
// (sensor_model.h), with units in the keys.

#include <string>

#include "imuwb/sim/simulator.h"

namespace imuwb::io {

std::string formatTruthJson(const sim::SimulationSpec& spec, const sim::SensorModel& model);
// The truth file's path for a session path: NAME.csv -> NAME.truth.json.
std::string truthPathFor(const std::string& session_path);

}  // namespace imuwb::io
