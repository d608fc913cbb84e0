// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// The `vibrating-hover` scenario: a multirotor that takes off, hovers and flies manoeuvres
// with sustained horizontal accelerations, lands, with the motors' vibration on its IMU.

#include <memory>
#include <random>

#include "imuwb/sim/trajectory.h"

namespace imuwb::sim {

std::unique_ptr<Trajectory> vibratingHover(std::mt19937_64& rng);

}  // namespace imuwb::sim
