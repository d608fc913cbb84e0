// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// The EKF's tunable parameters by name, with units, so that the CLI (`--set name=value`) and
// the GUI's filter panel edit the same things. Meanings: attitude_ekf.h.

#include <string>
#include <vector>

#include "imuwb/attitude_ekf.h"

namespace imuwb {

struct EkfParameter {
    const char* name;
    const char* unit;
    const char* description;
    double (*get)(const AttitudeEkfConfig&);
    void (*set)(AttitudeEkfConfig&, double);
    // The valid range, inclusive; a switch (unit "0/1") takes 0 or 1 only.
    double min, max;
};

const std::vector<EkfParameter>& ekfParameters();
// Throws std::invalid_argument naming the parameter and its range when `value` is outside it.
void checkEkfParameter(const EkfParameter& parameter, double value);
// Applies "name=value"; throws std::invalid_argument naming the unknown parameter or the bad
// value and the range.
void setEkfParameter(AttitudeEkfConfig& config, const std::string& assignment);

}  // namespace imuwb
