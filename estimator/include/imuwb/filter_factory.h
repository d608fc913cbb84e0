// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// The registered filters and their one default parameter set each (docs/estimator.md says
// how the defaults were chosen; they are not tuned per data set).

#include <memory>
#include <string>
#include <vector>

#include "imuwb/attitude_ekf.h"

namespace imuwb {

// "paper", "paper-naive", "robust", "gyro".
std::vector<std::string> filterNames();
bool isEkfFilter(const std::string& name);
// Default EKF configuration of a filter name; throws std::invalid_argument for "gyro" or an
// unknown name.
AttitudeEkfConfig defaultEkfConfig(const std::string& name);
// Throws std::invalid_argument with the list of known names for an unknown one.
std::unique_ptr<AttitudeFilter> makeFilter(const std::string& name);
std::unique_ptr<AttitudeFilter> makeFilter(const AttitudeEkfConfig& config);

}  // namespace imuwb
