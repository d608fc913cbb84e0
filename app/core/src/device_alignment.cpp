// SPDX-License-Identifier: GPL-3.0-or-later
#include "imuwb/io/device_alignment.h"

#include <algorithm>
#include <cmath>

#include "imuwb/calib/mounting_alignment.h"

namespace imuwb::io {

namespace {

calib::RateSeries gyroRates(const Session& s) {
    std::vector<double> t;
    std::vector<Vec3> gyro;
    for (const ImuSample& x : s.samples) {
        t.push_back(x.t_s);
        gyro.push_back(x.gyro_radps);
    }
    return calib::ratesFromGyro(t, gyro);
}

bool sentGyro(const Session& s) {
    return std::any_of(s.samples.begin(), s.samples.end(),
                       [](const ImuSample& x) { return x.gyro_radps.squaredNorm() > 0.0; });
}

calib::RateSeries referenceRates(const Session& s) {
    if (sentGyro(s)) return gyroRates(s);
    std::vector<double> t;
    std::vector<Quat> q;
    for (std::size_t k = 0; k < s.reference.size() && k < s.samples.size(); ++k)
        if (!isMissing(s.reference[k])) {
            t.push_back(s.samples[k].t_s);
            q.push_back(s.reference[k]);
        }
    return calib::ratesFromAttitudes(t, q);
}

}  // namespace

ReferenceTrack::ReferenceTrack(const Session& s) {
    for (std::size_t k = 0; k < s.reference.size() && k < s.samples.size(); ++k)
        if (!isMissing(s.reference[k])) {
            t_s_.push_back(s.samples[k].t_s);
            q_.push_back(s.reference[k]);
        }
    std::vector<double> dt;
    for (std::size_t k = 1; k < t_s_.size(); ++k) dt.push_back(t_s_[k] - t_s_[k - 1]);
    if (!dt.empty()) {
        std::nth_element(dt.begin(), dt.begin() + static_cast<std::ptrdiff_t>(dt.size() / 2),
                         dt.end());
        nominal_interval_s_ = dt[dt.size() / 2];
    }
}

void ReferenceTrack::add(double t, const Quat& q) {
    if (!t_s_.empty()) {
        const double dt = t - t_s_.back();
        if (!(dt > 0.0)) return;
        // A running mean of the intervals, a gap left out of it.
        if (nominal_interval_s_ == 0.0)
            nominal_interval_s_ = dt;
        else if (dt < 3.0 * nominal_interval_s_)
            nominal_interval_s_ += 0.02 * (dt - nominal_interval_s_);
    }
    t_s_.push_back(t);
    q_.push_back(q);
}

void ReferenceTrack::dropBefore(double t) {
    while (!t_s_.empty() && t_s_.front() < t) {
        t_s_.pop_front();
        q_.pop_front();
    }
}

std::optional<double> ReferenceTrack::latest() const {
    if (t_s_.empty()) return std::nullopt;
    return t_s_.back();
}

Quat ReferenceTrack::at(double t) const {
    const auto it = std::lower_bound(t_s_.begin(), t_s_.end(), t);
    if (it == t_s_.end()) return missingAttitude();
    const auto j = static_cast<std::size_t>(it - t_s_.begin());
    if (t_s_[j] == t) return q_[j];
    if (j == 0) return missingAttitude();
    const std::size_t i = j - 1;
    const double span = t_s_[j] - t_s_[i];
    if (span > 2.5 * nominal_interval_s_) return missingAttitude();
    return q_[i].slerp((t - t_s_[i]) / span, q_[j]);
}

namespace {
std::vector<Quat> rawReferenceAtBoard(const Session& board, const ReferenceTrack& track,
                                      const calib::ClockAlignment& clock) {
    std::vector<Quat> out;
    out.reserve(board.samples.size());
    for (const ImuSample& s : board.samples) out.push_back(track.at(clock.referenceTime(s.t_s)));
    return out;
}
}  // namespace

Quat alignedReferenceAt(const ReferenceTrack& track, const StoredAlignment& a, double board_t) {
    const Quat q = track.at(a.referenceTime(board_t));
    return isMissing(q) ? q
                        : calib::alignedReference(q, a.reference_to_board, a.heading_offset_rad);
}

std::string referenceRateSource(const Session& reference) {
    return sentGyro(reference) ? "its gyro" : "its attitudes";
}

StoredAlignment alignDevices(const Session& board, const Session& reference,
                             const std::vector<Quat>& board_attitude,
                             const std::string& heading_from) {
    StoredAlignment out;
    const auto aligned = calib::alignReference(gyroRates(board), referenceRates(reference));
    if (const auto* why = std::get_if<std::string>(&aligned)) {
        out.refused = *why;
        return out;
    }
    const calib::ReferenceAlignment& a = std::get<calib::ReferenceAlignment>(aligned);
    out.clock_t0_s = a.clock.t0_s;
    out.clock_offset_s = a.clock.offset_s;
    out.clock_offset_sigma_s = a.clock.offset_sigma_s;
    out.clock_drift = a.clock.drift;
    out.clock_drift_sigma = a.clock.drift_sigma;
    out.device_clock_offset_s = std::nan("");
    out.reference_to_board = a.mounting.reference_to_board;
    out.mounting_sigma_rad = a.mounting.sigma_rad;
    const std::vector<Quat> raw = rawReferenceAtBoard(board, ReferenceTrack(reference), a.clock);
    std::vector<Quat> qb, qr;
    for (std::size_t k = 0; k < raw.size() && k < board_attitude.size(); ++k)
        if (!isMissing(raw[k]) && !isMissing(board_attitude[k])) {
            qb.push_back(board_attitude[k]);
            qr.push_back(raw[k]);
        }
    const auto heading = calib::estimateHeadingOffset(qb, qr, out.reference_to_board);
    if (const auto* why = std::get_if<std::string>(&heading)) {
        out.refused = "heading: " + *why + " (the reference sent no attitude in the overlap)";
        return out;
    }
    out.heading_offset_rad = std::get<calib::HeadingOffset>(heading).offset_rad;
    out.heading_offset_sigma_rad = std::get<calib::HeadingOffset>(heading).sigma_rad;
    out.heading_from = heading_from;
    return out;
}

std::vector<Quat> alignedReferenceAtBoard(const Session& board, const Session& reference,
                                          const StoredAlignment& a) {
    const ReferenceTrack track(reference);
    std::vector<Quat> out;
    out.reserve(board.samples.size());
    for (const ImuSample& s : board.samples) out.push_back(alignedReferenceAt(track, a, s.t_s));
    return out;
}

double deviceClockOffset(const StoredAlignment& a, const SessionDevice& board,
                         const SessionDevice& reference) {
    if (!board.device_clock_at_first_sample_s || !reference.device_clock_at_first_sample_s)
        return std::nan("");
    return a.clock_offset_s + *reference.device_clock_at_first_sample_s -
           *board.device_clock_at_first_sample_s;
}

}  // namespace imuwb::io
