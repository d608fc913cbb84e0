// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// The simulated reference device of `board --reference-device` (issue 16, point 5): the same
// scenario's true motion as a second unit mounted beside the board would report it, in its own
// wire format on its own pty. Its body axes are turned from the board's by a fixed mounting
// (v_board = R v_reference), its earth frame by a heading offset H (its attitude is H q R, q the
// board's true attitude), its clock runs at t_reference = t_board (1 + drift) + offset, each
// sample leaves `latency` after the instant it measures, and its gyro has white noise. A skip
// of the board's scenario (SIGUSR1) is not followed: the reference plays the scenario's loop.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "imuwb/frames.h"
#include "imuwb/sim/trajectory.h"

namespace imuwb::cli {

struct SimulatedReferenceSpec {
    std::string protocol = "xsens";  // vectornav, xsens, ximu3, mavlink or native
    double rate_hz = 100.0;
    double offset_s = 0.25;
    double drift = 50e-6;  // s per s
    double latency_s = 0.005;
    double gyro_noise_radps = 0.002;
    Quat reference_to_board = Quat::Identity();
    double heading_offset_rad = 0.0;
    unsigned long seed = 1;
};

class SimulatedReference {
  public:
    SimulatedReference(SimulatedReferenceSpec spec, std::unique_ptr<sim::Trajectory> motion,
                       double loop_s);
    // The frames of every sample sent by board time `board_t_s` and not yet returned.
    std::vector<std::uint8_t> framesUntil(double board_t_s);
    const SimulatedReferenceSpec& spec() const { return spec_; }

  private:
    SimulatedReferenceSpec spec_;
    std::unique_ptr<sim::Trajectory> motion_;
    double loop_s_;
    std::uint64_t next_ = 0;
    std::uint64_t noise_state_;
    double gaussian();
};

}  // namespace imuwb::cli
