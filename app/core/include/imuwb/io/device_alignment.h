// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// A reference device's recording aligned with its board's (issue 16, points 3-4): the clock and
// the mounting from the two devices' angular rates (calib/clock_alignment.h,
// calib/mounting_alignment.h; the reference's rates from its gyro, or from its attitudes when
// it sent none), the heading offset between their earth frames against a board attitude, and
// the reference's attitude in the board's frames at every board sample, which is what a
// filter is compared with.

#include <string>
#include <vector>

#include "imuwb/imu_sample.h"
#include "imuwb/io/session_manifest.h"

namespace imuwb::io {

// `board_attitude`: one per board sample (a filter's estimate, or the attitude the board
// sent), `heading_from` says which. The result's `refused` holds the reason when the two cannot
// be aligned: too little motion, motion about one axis, too short an overlap, no attitude.
StoredAlignment alignDevices(const Session& board, const Session& reference,
                             const std::vector<Quat>& board_attitude,
                             const std::string& heading_from);

// Where the reference's rates were taken from: "its gyro" or "its attitudes".
std::string referenceRateSource(const Session& reference);

// The reference's attitude at each board sample's instant (its clock from `a`; slerp between
// its two samples around that instant, none across a gap in its stream), turned into the
// board's body and earth frames; missing (frames.h) where there is none. `a` must not be
// refused.
std::vector<Quat> alignedReferenceAtBoard(const Session& board, const Session& reference,
                                          const StoredAlignment& a);

// The device clock offset of `a` from the two devices' clocks at their first samples
// (manifest): reference clock = board clock + offset at board clock t0 + board origin.
double deviceClockOffset(const StoredAlignment& a, const SessionDevice& board,
                         const SessionDevice& reference);

}  // namespace imuwb::io
