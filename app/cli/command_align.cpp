// SPDX-License-Identifier: GPL-3.0-or-later
// `align BOARD REFERENCE`: the clock, mounting and heading offset between a board's recording
// and a reference device's recorded beside it (issue 16, points 3-4; calib/clock_alignment.h,
// calib/mounting_alignment.h), and the board's filter against the aligned reference.
#include <algorithm>
#include <cmath>
#include <cstdio>

#include <nlohmann/json.hpp>

#include "cli_support.h"
#include "commands.h"
#include "imuwb/calib/board_rotation.h"
#include "imuwb/calib/mounting_alignment.h"
#include "imuwb/evaluation.h"
#include "imuwb/filter_factory.h"
#include "imuwb/io/session_loader.h"
#include "imuwb/orientation_error.h"

namespace imuwb::cli {

namespace {
constexpr double kDeg = 180.0 / 3.14159265358979323846;

calib::RateSeries gyroRates(const Session& s) {
    std::vector<double> t;
    std::vector<Vec3> gyro;
    for (const ImuSample& x : s.samples) {
        t.push_back(x.t_s);
        gyro.push_back(x.gyro_radps);
    }
    return calib::ratesFromGyro(t, gyro);
}

// The reference's own gyro, or, when it sent none (all zero), the rates of its attitudes.
calib::RateSeries referenceRates(const Session& s, std::string& source) {
    bool any_gyro = false;
    for (const ImuSample& x : s.samples) any_gyro = any_gyro || x.gyro_radps.squaredNorm() > 0.0;
    if (any_gyro) {
        source = "its gyro";
        return gyroRates(s);
    }
    source = "its attitudes";
    std::vector<double> t;
    std::vector<Quat> q;
    for (std::size_t k = 0; k < s.reference.size() && k < s.samples.size(); ++k)
        if (!isMissing(s.reference[k])) {
            t.push_back(s.samples[k].t_s);
            q.push_back(s.reference[k]);
        }
    return calib::ratesFromAttitudes(t, q);
}

// The median interval between the board's samples (s): what "adjacent" means for attitudeAt.
double nominalInterval(const Session& board) {
    std::vector<double> dt;
    for (std::size_t k = 1; k < board.samples.size(); ++k)
        dt.push_back(board.samples[k].t_s - board.samples[k - 1].t_s);
    if (dt.empty()) return 0.0;
    std::nth_element(dt.begin(), dt.begin() + static_cast<std::ptrdiff_t>(dt.size() / 2), dt.end());
    return dt[dt.size() / 2];
}

// The board's attitude at board time t (slerp between its two samples around t); nullopt outside
// them or inside a gap in its stream (samples lost, a reconnect): a slerp across seconds of
// motion is no estimate, and it scored the filter 0.67 deg where the truth said 0.03.
std::optional<Quat> attitudeAt(const Session& board, const std::vector<Quat>& q, double t,
                               double max_interval_s) {
    const auto& s = board.samples;
    const auto it = std::lower_bound(s.begin(), s.end(), t,
                                     [](const ImuSample& a, double v) { return a.t_s < v; });
    if (it == s.begin() || it == s.end()) return std::nullopt;
    const auto j = static_cast<std::size_t>(it - s.begin()), i = j - 1;
    if (isMissing(q[i]) || isMissing(q[j]) || s[j].t_s - s[i].t_s > max_interval_s)
        return std::nullopt;
    const double a = (t - s[i].t_s) / std::max(1e-12, s[j].t_s - s[i].t_s);
    return q[i].slerp(a, q[j]);
}
}  // namespace

int runAlign(const ArgList& argv) {
    const Args args(argv, {"filter"}, {"json"});
    if (args.positional().size() != 2)
        throw UsageError("expected two recordings: BOARD REFERENCE (.csv, .raw, ...)");
    const std::string filter_name = args.value("filter", "robust");
    // "recorded": the attitude the board sent with its samples (an autopilot's, the
    // simulator's truth) instead of a filter's.
    std::unique_ptr<AttitudeFilter> filter;
    if (filter_name != "recorded") try {
            filter = makeFilter(filter_name);
        } catch (const std::invalid_argument& e) {
            throw UsageError(std::string(e.what()) + " (or recorded)");
        }
    const Session board = io::loadSession(args.positional()[0]);
    const Session reference = io::loadSession(args.positional()[1]);
    std::string rate_source;
    const auto aligned =
        calib::alignReference(gyroRates(board), referenceRates(reference, rate_source));
    if (const auto* why = std::get_if<std::string>(&aligned)) {
        std::fprintf(stderr, "align: %s and %s cannot be aligned: %s\n",
                     args.positional()[0].c_str(), args.positional()[1].c_str(), why->c_str());
        return 1;
    }
    const calib::ReferenceAlignment& a = std::get<calib::ReferenceAlignment>(aligned);
    // The board's estimate at each reference attitude's instant.
    const std::vector<Quat> estimate = filter ? runFilter(*filter, board.samples) : board.reference;
    if (estimate.size() != board.samples.size()) {
        std::fprintf(stderr, "align: %s has no recorded attitude (--filter recorded)\n",
                     args.positional()[0].c_str());
        return 1;
    }
    // Two and a half nominal intervals: one lost sample is bridged, a gap is not.
    const double max_interval_s = 2.5 * nominalInterval(board);
    std::vector<Quat> qb, qr;
    for (std::size_t k = 0; k < reference.reference.size() && k < reference.samples.size(); ++k) {
        if (isMissing(reference.reference[k])) continue;
        const double t_ref = reference.samples[k].t_s;
        const double t_b =
            (t_ref - a.clock.offset_s + a.clock.drift * a.clock.t0_s) / (1.0 + a.clock.drift);
        if (const auto q = attitudeAt(board, estimate, t_b, max_interval_s)) {
            qb.push_back(*q);
            qr.push_back(reference.reference[k]);
        }
    }
    const auto heading = calib::estimateHeadingOffset(qb, qr, a.mounting.reference_to_board);
    if (const auto* why = std::get_if<std::string>(&heading)) {
        std::fprintf(stderr, "align: no heading offset: %s (the reference sent no attitude)\n",
                     why->c_str());
        return 1;
    }
    const calib::HeadingOffset& h = std::get<calib::HeadingOffset>(heading);
    double sum = 0.0;
    for (std::size_t k = 0; k < qb.size(); ++k) {
        const Quat ref =
            calib::alignedReference(qr[k], a.mounting.reference_to_board, h.offset_rad);
        const double e = orientationError(qb[k], ref).total_rad * kDeg;
        sum += e * e;
    }
    const double rmse_deg = std::sqrt(sum / static_cast<double>(qb.size()));
    const EulerZyx m = eulerFromQuat(a.mounting.reference_to_board);
    const std::string spec = calib::matrixSpec(a.mounting.reference_to_board.toRotationMatrix());
    if (args.flag("json")) {
        nlohmann::json j;
        j["clock_offset_ms"] = 1e3 * a.clock.offset_s;
        j["clock_offset_sigma_ms"] = 1e3 * a.clock.offset_sigma_s;
        j["clock_t0_s"] = a.clock.t0_s;
        j["clock_drift_ppm"] = 1e6 * a.clock.drift;
        j["clock_drift_sigma_ppm"] = 1e6 * a.clock.drift_sigma;
        j["clock_windows_used"] = a.clock.windows_used;
        j["clock_windows"] = a.clock.windows;
        j["mounting_rpy_deg"] = {m.roll_rad * kDeg, m.pitch_rad * kDeg, m.yaw_rad * kDeg};
        j["mounting_sigma_deg"] = {a.mounting.sigma_rad.x() * kDeg, a.mounting.sigma_rad.y() * kDeg,
                                   a.mounting.sigma_rad.z() * kDeg};
        j["mounting_spec"] = spec;
        j["mounting_residual_rms_radps"] = a.mounting.residual_rms_radps;
        j["mounting_pairs"] = a.mounting.pairs;
        j["heading_offset_deg"] = h.offset_rad * kDeg;
        j["heading_offset_sigma_deg"] = h.sigma_rad * kDeg;
        j["reference_rates_from"] = rate_source;
        j["filter"] = filter_name;
        j["rmse_against_aligned_reference_deg"] = rmse_deg;
        j["compared_samples"] = qb.size();
        std::printf("%s\n", j.dump(2).c_str());
        return 0;
    }
    std::printf(
        "clock: reference time = board time %+.3f ms (sigma %.3f) at board %.1f s, drift %+.1f ppm "
        "(sigma %.1f), from %zu of %zu windows\n",
        1e3 * a.clock.offset_s, 1e3 * a.clock.offset_sigma_s, a.clock.t0_s, 1e6 * a.clock.drift,
        1e6 * a.clock.drift_sigma, a.clock.windows_used, a.clock.windows);
    std::printf(
        "mounting (reference axes to board axes): roll %.3f, pitch %.3f, yaw %.3f deg, sigma "
        "(%.3f, %.3f, %.3f) deg, from %zu rate pairs (reference rates from %s)\n  as a rotation "
        "spec: %s\n",
        m.roll_rad * kDeg, m.pitch_rad * kDeg, m.yaw_rad * kDeg, a.mounting.sigma_rad.x() * kDeg,
        a.mounting.sigma_rad.y() * kDeg, a.mounting.sigma_rad.z() * kDeg, a.mounting.pairs,
        rate_source.c_str(), spec.c_str());
    std::printf("heading offset between the earth frames: %.3f deg (sigma %.3f)\n",
                h.offset_rad * kDeg, h.sigma_rad * kDeg);
    std::printf("%s against the aligned reference: RMSE %.3f deg over %zu samples\n",
                filter_name.c_str(), rmse_deg, qb.size());
    return 0;
}

}  // namespace imuwb::cli
