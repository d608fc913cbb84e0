// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Motion profiles of the simulator: the true attitude, body rate and specific force as
// functions of time. Frames: see frames.h.

#include <memory>
#include <string>
#include <vector>

#include "imuwb/frames.h"

namespace imuwb::sim {

struct MotionState {
    Quat attitude = Quat::Identity();         // body to NED
    Vec3 rate_radps = Vec3::Zero();           // body rate, body axes
    Vec3 specific_force_mps2 = Vec3::Zero();  // body axes (what an ideal accelerometer reads)
};

// One scenario of a sequence (workbench-demo) and when it plays [s].
struct ScenarioPart {
    std::string scenario;
    double begin_s = 0.0, end_s = 0.0;
};

class Trajectory {
  public:
    virtual ~Trajectory() = default;
    virtual MotionState at(double t_s) const = 0;
    // A suggested session length for the scenario [s].
    virtual double defaultDuration_s() const = 0;
    // The scenarios it plays one after another, without the turns between them; a single
    // scenario is one part that has no name.
    virtual std::vector<ScenarioPart> parts() const { return {{"", 0.0, defaultDuration_s()}}; }
};

// The scenario names: static, static-long, tumble, six-pose, paper-linear-accel, hover,
// vibrating-hover (a multirotor flight with manoeuvres, linear rotor drag, motor vibration
// at 85-250 Hz that aliases at any sample rate, and three resonance bursts past 16 g),
// workbench-demo (tumble, six-pose, a still minute, hover: the calibration wizard's order,
// then a flight), align-wiggle (turned briskly by hand about all axes: what aligning a
// reference device needs).
std::vector<std::string> scenarioNames();
// Throws std::invalid_argument listing the known names for an unknown one. `seed` varies the
// manoeuvre details where a scenario has random parts (gusts, push strengths).
std::unique_ptr<Trajectory> makeTrajectory(const std::string& scenario, unsigned long seed);
// The part of `trajectory` that plays `scenario`; throws std::invalid_argument when none does.
ScenarioPart scenarioPart(const Trajectory& trajectory, const std::string& scenario);

// Body rate implied by an attitude function, by central differences of q(t):
// omega = 2 Im(conj(q) (x) dq/dt). Used by the analytic profiles.
template <class AttitudeFn>
Vec3 bodyRateOf(const AttitudeFn& attitude_at, double t_s) {
    constexpr double h = 1e-5;
    const Quat q = attitude_at(t_s);
    Quat qa = attitude_at(t_s + h), qb = attitude_at(t_s - h);
    if (qa.dot(q) < 0) qa.coeffs() *= -1.0;
    if (qb.dot(q) < 0) qb.coeffs() *= -1.0;
    const Quat dq((qa.coeffs() - qb.coeffs()) / (2.0 * h));
    return 2.0 * (q.conjugate() * dq).vec();
}

}  // namespace imuwb::sim
