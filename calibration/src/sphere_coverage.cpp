// SPDX-License-Identifier: GPL-3.0-or-later
#include "imuwb/calib/sphere_coverage.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace imuwb::calib {

int sphereCell(const Vec3& d) {
    const int band = std::clamp(static_cast<int>(std::floor((d.z() + 1.0) * 5.0)), 0, 9);
    const double lon = std::atan2(d.y(), d.x()) + std::numbers::pi;  // 0 .. 2 pi
    const int sector = std::clamp(static_cast<int>(lon / (2.0 * std::numbers::pi) * 10.0), 0, 9);
    return band * 10 + sector;
}

SphereCellBounds sphereCellBounds(int cell) {
    const int band = cell / 10, sector = cell % 10;
    const double step = 2.0 * std::numbers::pi / 10.0;
    return {band * 0.2 - 1.0, band * 0.2 - 0.8, -std::numbers::pi + sector * step,
            -std::numbers::pi + (sector + 1) * step};
}

int SphereCoverage::cellsHit() const {
    return static_cast<int>(
        std::count_if(counts.begin(), counts.end(), [](int c) { return c > 0; }));
}

double SphereCoverage::motionCalGaps() const {
    double gaps = 0.0;
    for (int c : counts) gaps += c == 0 ? 1.0 : c == 1 ? 0.2 : c == 2 ? 0.01 : 0.0;
    return gaps;
}

std::vector<std::string> SphereCoverage::missingAxes(const std::string& vector_name) const {
    static const char* names[6] = {"+X", "-X", "+Y", "-Y", "+Z", "-Z"};
    std::vector<std::string> out;
    for (int i = 0; i < 6; ++i)
        if (!axis_seen[i])
            out.push_back(std::string("no samples with the ") + names[i] + " axis pointing along " +
                          vector_name);
    return out;
}

SphereCoverage sphereCoverage(const std::vector<Vec3>& directions) {
    SphereCoverage c;
    const double cos45 = std::sqrt(0.5);
    for (const Vec3& d : directions) {
        ++c.counts[sphereCell(d)];
        for (int axis = 0; axis < 3; ++axis) {
            if (d(axis) > cos45) c.axis_seen[2 * axis] = true;
            if (d(axis) < -cos45) c.axis_seen[2 * axis + 1] = true;
        }
    }
    return c;
}

}  // namespace imuwb::calib
