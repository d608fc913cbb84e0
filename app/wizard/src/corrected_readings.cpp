// SPDX-License-Identifier: GPL-3.0-or-later
#include "imuwb/wizard/corrected_readings.h"

#include "imuwb/flightlog/flight_log_session.h"

namespace imuwb::wizard {

void CorrectedReadings::note(const Session& source) {
    for (const char* section : {"magnetometer", "accelerometer", "gyroscope", "thermal"})
        flightlog::mergeCorrections(by_section_[section],
                                    flightlog::sectionCorrections(source, section));
}

std::vector<std::string> CorrectedReadings::of(const std::string& section) const {
    const auto it = by_section_.find(section);
    return it == by_section_.end() ? std::vector<std::string>{} : it->second;
}

}  // namespace imuwb::wizard
