// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Coverage of the unit sphere by measured directions, on 100 equal-area cells: 10 bands of
// equal height in z (equal area by Archimedes' hat-box theorem) times 10 sectors in longitude.

#include <array>
#include <string>
#include <vector>

#include "imuwb/frames.h"

namespace imuwb::calib {

struct SphereCoverage {
    static constexpr int kCells = 100;
    std::array<int, kCells> counts{};
    int cellsHit() const;
    double percentHit() const { return cellsHit(); }  // 100 cells: one cell is one percent
    // MotionCal's gap figure: an empty cell counts 1, one point 0.2, two points 0.01 (percent).
    double motionCalGaps() const;
    // The body axes (+X, -X, ...) that never came within 45 deg of the measured vector, as
    // phrases for the user: "no samples with the -Z axis pointing along the earth's field".
    std::vector<std::string> missingAxes(const std::string& vector_name) const;
    std::array<bool, 6> axis_seen{};  // +X, -X, +Y, -Y, +Z, -Z within 45 deg
};

int sphereCell(const Vec3& unit_direction);
// The cell's extent: z from z_low to z_high, longitude atan2(y, x) from lon_low to lon_high.
struct SphereCellBounds {
    double z_low = 0.0, z_high = 0.0, lon_low_rad = 0.0, lon_high_rad = 0.0;
};
SphereCellBounds sphereCellBounds(int cell);
SphereCoverage sphereCoverage(const std::vector<Vec3>& directions);

}  // namespace imuwb::calib
