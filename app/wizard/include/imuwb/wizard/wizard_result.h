// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// The calibration wizard's result: each finished step's data through calibration_run.h, one
// after another so that each can use the one before:
//   accelerometer step  -> accelerometer; gyro bias, scale and misalignment (the turns
//                          between the poses)
//   magnetometer step   -> hard and soft iron; their alignment to the accelerometer
//   gyro step           -> gyro bias (replacing the poses' one) and, from ten minutes or
//                          more, the noise model
//   temperature step    -> the thermal section (gyro bias and accelerometer shift against
//                          temperature), optional
// A step that was not done leaves its sections as they are in the base profile. A section
// fitted to readings a flight log's stored calibration had corrected (corrected_readings.h) is
// named in fitted_on_corrected_log with the parameters that had.

#include <optional>
#include <string>
#include <vector>

#include "imuwb/calib/calibration_run.h"
#include "imuwb/io/calibration_json.h"
#include "imuwb/wizard/accelerometer_step.h"
#include "imuwb/wizard/corrected_readings.h"
#include "imuwb/wizard/gyroscope_step.h"
#include "imuwb/wizard/magnetometer_step.h"
#include "imuwb/wizard/temperature_step.h"

namespace imuwb::wizard {

struct WizardResult {
    calib::CalibrationProfile profile;
    std::optional<calib::CalibrationRun> accelerometer, magnetometer, gyroscope;
    std::optional<calib::ThermalFit> thermal;
    // What was refused or skipped, for the user.
    std::vector<std::string> notes;
    // Section -> the stored parameters that corrected its readings (io::kLogCorrectedKey).
    io::LogCorrectedSections fitted_on_corrected_log;
};

// Throws calib::CalibrationRefused when no step has data to fit.
WizardResult finishCalibration(const MagnetometerStep& magnetometer,
                               const AccelerometerStep& accelerometer,
                               const GyroscopeStep& gyroscope,
                               const calib::CalibrationProfile& base, const std::string& board,
                               const TemperatureStep& temperature = TemperatureStep{},
                               const StepReadings& fed_by = StepReadings{});

}  // namespace imuwb::wizard
