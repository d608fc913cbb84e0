// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// The corrections already in the readings that fed the wizard's steps. A flight log's readings
// were corrected by the board's stored calibration (flightlog::loggedCorrections), and so are an
// autopilot's live stream's (flightlog::streamCorrections), so a step fed by them fits what is
// left on top of that calibration: the wizard's result
// records it for each section (io::kLogCorrectedKey), and export and send refuse it
// (io::logResidualRefusal), as the CLI's do.

#include <map>
#include <string>
#include <vector>

#include "imuwb/imu_sample.h"

namespace imuwb::wizard {

class CorrectedReadings {
  public:
    // `source`'s samples went into the step: what corrected them is added, for each section a
    // step can fit (flightlog::sectionCorrections).
    void note(const Session& source);
    void clear() { by_section_.clear(); }
    // The parameters, each once, in the order first seen; empty when none corrected the
    // readings `section` ("magnetometer", "accelerometer", "gyroscope", "thermal") is fitted to.
    std::vector<std::string> of(const std::string& section) const;

  private:
    std::map<std::string, std::vector<std::string>> by_section_;
};

// What fed each of the wizard's steps (wizard_result.h says which sections each step fits).
struct StepReadings {
    CorrectedReadings magnetometer, accelerometer, gyroscope, temperature;
};

}  // namespace imuwb::wizard
