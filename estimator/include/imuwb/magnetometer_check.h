// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Whether a session's magnetometer can aid a filter at all. A log without a magnetometer
// topic, a board that sends zeros, or a field that never changes (a stuck sensor, a column
// nobody filled) cannot: filters then run in 6D, without heading correction.

#include <string>
#include <vector>

#include "imuwb/imu_sample.h"

namespace imuwb {

struct MagnetometerCheck {
    bool usable = false;
    std::string reason;  // why not, when not usable
};

MagnetometerCheck checkMagnetometer(const std::vector<ImuSample>& samples);

// Sets every reading to zero, which every filter takes as "no reading" (sample_gate.h).
void removeMagnetometer(std::vector<ImuSample>& samples);

}  // namespace imuwb
