// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// A reference device's recording aligned with its board's (issue 16, points 3-4): the clock and
// the mounting from the two devices' angular rates (calib/clock_alignment.h,
// calib/mounting_alignment.h; the reference's rates from its gyro, or from its attitudes when
// it sent none), the heading offset between their earth frames against a board attitude, and
// the reference's attitude in the board's frames at every board sample, which is what a
// filter is compared with.

#include <deque>
#include <optional>
#include <string>
#include <vector>

#include "imuwb/imu_sample.h"
#include "imuwb/io/session_manifest.h"

namespace imuwb::io {

// A reference's attitudes on its own clock, in time order: a recording's, or a live stream's as
// it arrives. at(t) slerps between the two around t and gives none across a gap (over 2.5
// nominal intervals: a lost sample or two are bridged, a reconnect is not; a slerp across
// seconds of motion is no reference).
class ReferenceTrack {
  public:
    ReferenceTrack() = default;
    explicit ReferenceTrack(const Session& reference);  // the samples that carry an attitude
    void add(double t_s, const Quat& attitude);         // after the last one
    void dropBefore(double t_s);
    std::optional<double> latest() const;
    Quat at(double t_s) const;  // missing (frames.h) outside the track or inside a gap

  private:
    std::deque<double> t_s_;
    std::deque<Quat> q_;
    double nominal_interval_s_ = 0.0;  // the median of a recording; a running mean live
};

// `board_attitude`: one per board sample (a filter's estimate, or the attitude the board
// sent), `heading_from` says which. The result's `refused` holds the reason when the two cannot
// be aligned: too little motion, motion about one axis, too short an overlap, no attitude.
StoredAlignment alignDevices(const Session& board, const Session& reference,
                             const std::vector<Quat>& board_attitude,
                             const std::string& heading_from);

// Where the reference's rates were taken from: "its gyro" or "its attitudes".
std::string referenceRateSource(const Session& reference);

// The reference's attitude at each board sample's instant (its clock from `a`, ReferenceTrack),
// turned into the board's body and earth frames; missing (frames.h) where there is none. `a`
// must not be refused.
std::vector<Quat> alignedReferenceAtBoard(const Session& board, const Session& reference,
                                          const StoredAlignment& a);

// The reference's attitude at board time `board_t_s` in the board's frames (missing where the
// track has none); `a` must not be refused.
Quat alignedReferenceAt(const ReferenceTrack& track, const StoredAlignment& a, double board_t_s);

// The device clock offset of `a` from the two devices' clocks at their first samples
// (manifest): reference clock = board clock + offset at board clock t0 + board origin.
double deviceClockOffset(const StoredAlignment& a, const SessionDevice& board,
                         const SessionDevice& reference);

}  // namespace imuwb::io
