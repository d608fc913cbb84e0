// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// What `calibrate` reports: the quality blocks of the profile (JSON) and the human-readable
// summary, in user units (uT, mg, deg/s, deg).

#include <nlohmann/json.hpp>

#include "imuwb/calib/calibration_run.h"

namespace imuwb::cli {

// The profile's "quality" block; dt_s is the session's sample interval.
nlohmann::ordered_json calibrationQualityJson(const calib::CalibrationRun& run, double dt_s);
void printCalibrationRun(const calib::CalibrationRun& run);

}  // namespace imuwb::cli
