// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// The fixed rotation between a reference device's body axes and the board's (issue 16, point
// 4), from the two rate vectors once their clocks agree (clock_alignment.h), and the offset
// between the headings of their two earth frames. Frames and quaternions: frames.h.
//
// Mounting: omega_board = R omega_reference, R the reference-to-board rotation that minimises
// sum w_k |omega_board,k - R omega_reference,k|^2: Wahba's problem, solved by SVD of
// B = sum w_k omega_board,k omega_reference,k^T as R = U diag(1, 1, det U det V) V^T (Markley
// 1988). Robust: three reweightings with Huber weights at 3x the median residual. Its
// covariance for small rotation errors is sigma^2 (sum w_k [omega_ref,k]x^T [omega_ref,k]x)^-1
// with sigma^2 the residual variance (Markley & Crassidis 2014, §5.4). Refused when the motion
// turns about one axis only: the rotation about that axis is then not observable.
//
// Heading: with the board's attitude q_b (board body to its earth frame) and the reference's q_r
// (reference body to its earth frame), q_r = H q_b R for an earth-to-earth rotation H; H's yaw is
// the heading offset (the mean over the samples, circular), its tilt is what the two attitude
// solutions disagree on.

#include <string>
#include <variant>

#include "imuwb/calib/clock_alignment.h"

namespace imuwb::calib {

struct MountingAlignment {
    Quat reference_to_board = Quat::Identity();
    Vec3 sigma_rad = Vec3::Zero();  // about the board's x, y, z
    double residual_rms_radps = 0.0;
    std::size_t pairs = 0;
    // The second-largest over the largest eigenvalue of the reference rates' scatter: how well
    // the motion excited a second axis (refused below kMinSecondAxis).
    double excitation_ratio = 0.0;
};
inline constexpr double kMinSecondAxis = 0.02;

// The reference's samples are paired with the board's rate at the same instant (the clock's
// board time of each, linear interpolation); pairs slower than 0.05 rad/s are left out.
std::variant<MountingAlignment, std::string> estimateMounting(const RateSeries& board,
                                                              const RateSeries& reference,
                                                              const ClockAlignment& clock);

// Clock and mounting together: the clock from |omega|, the mounting with it, the clock again
// from the rate vectors turned by that mounting, and the mounting again with the better clock.
// The reason ("clock: ..." or "mounting: ...") when either is refused.
struct ReferenceAlignment {
    ClockAlignment clock;
    MountingAlignment mounting;
};
std::variant<ReferenceAlignment, std::string> alignReference(
    const RateSeries& board, const RateSeries& reference,
    const ClockAlignmentOptions& options = {});

struct HeadingOffset {
    double offset_rad = 0.0, sigma_rad = 0.0;  // the yaw of H, in (-pi, pi]
    std::size_t samples = 0;
};
// From attitude pairs at the same instants; refused without any pair.
std::variant<HeadingOffset, std::string> estimateHeadingOffset(
    const std::vector<Quat>& board_attitude, const std::vector<Quat>& reference_attitude,
    const Quat& reference_to_board);

// The reference's attitude turned into the board's body and earth frames, for comparing it
// with the board's estimate: Rz(-heading) q_r R^-1.
Quat alignedReference(const Quat& reference_attitude, const Quat& reference_to_board,
                      double heading_offset_rad);

}  // namespace imuwb::calib
