// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// For the magnetometer's partial-coverage tests and its sigma-coverage bench: the magnetometer
// samples of a simulated session restricted to part of the sphere, the way a user who turns
// the board only so far produces them.

#include <cmath>
#include <vector>

#include "imuwb/calib/sphere_coverage.h"
#include "imuwb/imu_sample.h"
#include "imuwb/sim/simulator.h"

namespace imuwb::partial_coverage {

// The earth's field in the body at sample k, as a unit vector (frames.h).
inline Vec3 trueFieldDirection(const sim::SimulatedSession& sim, std::size_t k) {
    return (sim.session.truth[k].conjugate() * sim.sensor.earth_field_ned_uT).normalized();
}

// The samples whose true body-frame field direction lies within `half_angle_rad` of
// `centre_body` (unit): a tumble that never turned the board further than that.
inline std::vector<Vec3> capOf(const sim::SimulatedSession& sim, const Vec3& centre_body,
                               double half_angle_rad) {
    std::vector<Vec3> out;
    const double min_dot = std::cos(half_angle_rad);
    for (std::size_t k = 0; k < sim.session.samples.size(); ++k)
        if (trueFieldDirection(sim, k).dot(centre_body) >= min_dot)
            out.push_back(sim.session.samples[k].mag_uT);
    return out;
}

// The first `seconds` of the session's magnetometer samples.
inline std::vector<Vec3> firstSecondsOf(const sim::SimulatedSession& sim, double seconds) {
    std::vector<Vec3> out;
    for (const ImuSample& s : sim.session.samples)
        if (s.t_s < seconds) out.push_back(s.mag_uT);
    return out;
}

// The true coverage of those samples: percent of the 100 cells the true directions hit.
inline double trueCapCoverage(const sim::SimulatedSession& sim, const Vec3& centre_body,
                              double half_angle_rad) {
    std::vector<Vec3> directions;
    for (std::size_t k = 0; k < sim.session.samples.size(); ++k) {
        const Vec3 d = trueFieldDirection(sim, k);
        if (d.dot(centre_body) >= std::cos(half_angle_rad)) directions.push_back(d);
    }
    return calib::sphereCoverage(directions).percentHit();
}

}  // namespace imuwb::partial_coverage
