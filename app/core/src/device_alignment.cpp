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

// The reference's own attitudes with their times (the samples that carry one).
struct Attitudes {
    std::vector<double> t_s;
    std::vector<Quat> q;
    double nominal_interval_s = 0.0;
};

Attitudes referenceAttitudes(const Session& s) {
    Attitudes a;
    for (std::size_t k = 0; k < s.reference.size() && k < s.samples.size(); ++k)
        if (!isMissing(s.reference[k])) {
            a.t_s.push_back(s.samples[k].t_s);
            a.q.push_back(s.reference[k]);
        }
    std::vector<double> dt;
    for (std::size_t k = 1; k < a.t_s.size(); ++k) dt.push_back(a.t_s[k] - a.t_s[k - 1]);
    if (!dt.empty()) {
        std::nth_element(dt.begin(), dt.begin() + static_cast<std::ptrdiff_t>(dt.size() / 2),
                         dt.end());
        a.nominal_interval_s = dt[dt.size() / 2];
    }
    return a;
}

// The reference's attitude (its own frames) at its time t: slerp between the two around t, none
// across a gap (over 2.5 nominal intervals: a lost sample or two are bridged, a reconnect is
// not; a slerp across seconds of motion is no reference).
Quat attitudeAt(const Attitudes& a, double t) {
    const auto it = std::lower_bound(a.t_s.begin(), a.t_s.end(), t);
    if (it == a.t_s.end()) return missingAttitude();
    const auto j = static_cast<std::size_t>(it - a.t_s.begin());
    if (a.t_s[j] == t) return a.q[j];
    if (j == 0) return missingAttitude();
    const std::size_t i = j - 1;
    const double span = a.t_s[j] - a.t_s[i];
    if (span > 2.5 * a.nominal_interval_s) return missingAttitude();
    return a.q[i].slerp((t - a.t_s[i]) / span, a.q[j]);
}

std::vector<Quat> rawReferenceAtBoard(const Session& board, const Attitudes& ref,
                                      const calib::ClockAlignment& clock) {
    std::vector<Quat> out;
    out.reserve(board.samples.size());
    for (const ImuSample& s : board.samples) out.push_back(attitudeAt(ref, clock.referenceTime(s.t_s)));
    return out;
}

calib::ClockAlignment clockOf(const StoredAlignment& a) {
    calib::ClockAlignment c;
    c.t0_s = a.clock_t0_s;
    c.offset_s = a.clock_offset_s;
    c.drift = a.clock_drift;
    return c;
}

}  // namespace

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
    const std::vector<Quat> raw = rawReferenceAtBoard(board, referenceAttitudes(reference), a.clock);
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
    std::vector<Quat> out = rawReferenceAtBoard(board, referenceAttitudes(reference), clockOf(a));
    for (Quat& q : out)
        if (!isMissing(q))
            q = calib::alignedReference(q, a.reference_to_board, a.heading_offset_rad);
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
