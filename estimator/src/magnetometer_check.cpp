// SPDX-License-Identifier: GPL-3.0-or-later
#include "imuwb/magnetometer_check.h"

namespace imuwb {

namespace {
// A reading below this [uT] is "no reading" (the filters' SampleGateConfig::min_vector_norm).
constexpr double kNoReading_uT = 1e-6;
}  // namespace

MagnetometerCheck checkMagnetometer(const std::vector<ImuSample>& samples) {
    const Vec3* first = nullptr;
    bool changes = false;
    for (const ImuSample& s : samples) {
        if (!s.mag_uT.allFinite() || s.mag_uT.norm() < kNoReading_uT) continue;
        if (!first) {
            first = &s.mag_uT;
        } else if (s.mag_uT != *first) {
            changes = true;
            break;
        }
    }
    if (!first) return {false, "every reading is zero or missing"};
    if (!changes)
        return {false, "every reading is the same vector (a stuck sensor or an unfilled field)"};
    return {true, ""};
}

void removeMagnetometer(std::vector<ImuSample>& samples) {
    for (ImuSample& s : samples) s.mag_uT.setZero();
}

}  // namespace imuwb
