// SPDX-License-Identifier: GPL-3.0-or-later
#include "simulated_reference.h"

#include <cmath>

#include "imuwb/protocol/encoder.h"

namespace imuwb::cli {

SimulatedReference::SimulatedReference(SimulatedReferenceSpec spec,
                                       std::unique_ptr<sim::Trajectory> motion, double loop_s)
    : spec_(std::move(spec)),
      motion_(std::move(motion)),
      loop_s_(loop_s),
      noise_state_(spec_.seed * 0x9E3779B97F4A7C15ull + 1) {}

double SimulatedReference::gaussian() {
    // Box-Muller on a 64-bit LCG (Knuth's MMIX constants): reproducible across platforms.
    auto uniform = [&] {
        noise_state_ = noise_state_ * 6364136223846793005ull + 1442695040888963407ull;
        return (static_cast<double>(noise_state_ >> 11) + 0.5) / 9007199254740992.0;
    };
    return std::sqrt(-2.0 * std::log(uniform())) *
           std::cos(2.0 * 3.14159265358979323846 * uniform());
}

std::vector<std::uint8_t> SimulatedReference::framesUntil(double board_t_s) {
    std::vector<std::uint8_t> out;
    const Quat H(Eigen::AngleAxisd(spec_.heading_offset_rad, Vec3::UnitZ()));
    const Quat& R = spec_.reference_to_board;
    for (;; ++next_) {
        const double t_ref = static_cast<double>(next_) / spec_.rate_hz;
        const double t_board = (t_ref - spec_.offset_s) / (1.0 + spec_.drift);
        if (t_board < 0.0) continue;  // its clock started before the board's
        if (t_board + spec_.latency_s > board_t_s) break;
        const sim::MotionState m = motion_->at(std::fmod(t_board, loop_s_));
        protocol::WireSample w;
        w.sequence = static_cast<std::uint32_t>(next_);
        w.sample.t_s = t_ref;
        const Quat to_reference = R.conjugate();
        // The mean rate over the interval that ends at the sample, as the board's (frames.h).
        const double interval_s = 1.0 / (spec_.rate_hz * (1.0 + spec_.drift));
        const Quat before = motion_->at(std::fmod(t_board - interval_s, loop_s_)).attitude;
        const Eigen::AngleAxisd step(before.conjugate() * m.attitude);
        w.sample.gyro_radps = to_reference * (step.axis() * (step.angle() / interval_s)) +
                              spec_.gyro_noise_radps * Vec3(gaussian(), gaussian(), gaussian());
        w.sample.acc_mps2 = to_reference * m.specific_force_mps2;
        // A 48 uT field, 60 deg dip, in the board's earth frame, seen in the reference's axes.
        const Vec3 field_ned(24.0, 0.0, 41.6);
        w.sample.mag_uT = to_reference * (m.attitude.conjugate() * field_ned);
        w.reference = (H * m.attitude * R).normalized();
        const auto bytes = protocol::encodeSample(spec_.protocol, w);
        out.insert(out.end(), bytes.begin(), bytes.end());
    }
    return out;
}

}  // namespace imuwb::cli
