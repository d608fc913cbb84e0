// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// For the calibration tests: a simulated sensor's true errors as the profile's sections.

#include "imuwb/calib/calibration_profile.h"
#include "imuwb/sim/sensor_model.h"

namespace imuwb::sensor_truth {

inline calib::AccelerometerCalibration trueAccelerometer(const sim::SensorModel& m) {
    calib::AccelerometerCalibration a;
    a.bias_mps2 = m.acc.bias_mps2;
    a.scale = m.acc.scale;
    a.misalignment_rad = m.acc.misalignment_rad;
    return a;
}

}  // namespace imuwb::sensor_truth
