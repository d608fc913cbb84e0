// SPDX-License-Identifier: GPL-3.0-or-later
#include "imuwb/evaluation.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <optional>
#include <stdexcept>

#include "imuwb/orientation_error.h"

namespace imuwb {

namespace {
constexpr double kDegPerRad = 180.0 / std::numbers::pi;

double wrapAngle(double a) { return std::remainder(a, 2.0 * std::numbers::pi); }
}  // namespace

std::vector<Quat> runFilter(AttitudeFilter& filter, const std::vector<ImuSample>& samples,
                            double* filter_seconds) {
    std::vector<Quat> out;
    out.reserve(samples.size());
    const auto start = std::chrono::steady_clock::now();
    for (const ImuSample& s : samples) {
        const bool accepted = filter.update(s);
        out.push_back(accepted && filter.initialised() ? filter.attitude() : missingAttitude());
    }
    const auto stop = std::chrono::steady_clock::now();
    if (filter_seconds) *filter_seconds = std::chrono::duration<double>(stop - start).count();
    return out;
}

namespace {

// Whether sample i counts: in the session's scored part and inside the options' window.
bool counts(const Session& session, std::size_t i, const EvaluationOptions& options) {
    if (!session.scored.empty() && !session.scored[i]) return false;
    const double t = session.samples[i].t_s;
    return t >= options.from_s && t <= options.to_s;
}

std::string seconds(double t) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%g", t);
    return buf;
}

std::string nothingScoredReason(const Session& session, const std::vector<Quat>& estimates,
                                const std::vector<Quat>& reference,
                                const EvaluationOptions& options) {
    std::size_t in_window = 0, with_reference = 0;
    for (std::size_t i = 0; i < estimates.size(); ++i) {
        if (!counts(session, i, options)) continue;
        ++in_window;
        if (!isMissing(reference[i])) ++with_reference;
    }
    // Only the bounds the user gave: an open one is infinite, and "-inf" is not a time.
    const bool from = std::isfinite(options.from_s), to = std::isfinite(options.to_s);
    const std::string window =
        from && to ? " between " + seconds(options.from_s) + " and " + seconds(options.to_s) + " s"
        : from     ? " from " + seconds(options.from_s) + " s on"
        : to       ? " up to " + seconds(options.to_s) + " s"
                   : "";
    if (session.samples.empty()) return "nothing to score: the session has no samples";
    if (in_window == 0)
        return "nothing to score: no sample" + window + " is in the scored part (the session " +
               "runs from " + seconds(session.samples.front().t_s) + " to " +
               seconds(session.samples.back().t_s) + " s)";
    if (with_reference == 0)
        return "nothing to score: none of the " + std::to_string(in_window) + " samples" + window +
               " has a reference attitude";
    return "nothing to score: the filter produced no attitude for the " +
           std::to_string(with_reference) + " samples" + window + " that have a reference";
}

// Rotation about the earth's vertical that gives the estimate the reference's heading.
Quat headingAlignment(const Quat& estimate, const Quat& reference) {
    const Quat e = reference * estimate.conjugate();
    const double yaw = 2.0 * std::atan2(e.z(), e.w());
    return Quat(Eigen::AngleAxisd(yaw, Vec3::UnitZ()));
}

}  // namespace

EvaluationResult scoreEstimates(const std::vector<Quat>& estimates,
                                const std::vector<Quat>& reference, const Session& session,
                                const EvaluationOptions& options) {
    if (estimates.size() != reference.size() || estimates.size() != session.samples.size())
        throw std::invalid_argument("estimates, reference and samples differ in length");
    std::vector<double> total, heading, inclination, roll, pitch, yaw;
    EvaluationResult r;
    std::optional<Quat> alignment;
    for (std::size_t i = 0; i < estimates.size(); ++i) {
        if (!counts(session, i, options)) continue;
        if (isMissing(reference[i]) || isMissing(estimates[i])) continue;
        if (options.align_initial_heading && !alignment)
            alignment = headingAlignment(estimates[i], reference[i]);
        const Quat estimate = alignment ? *alignment * estimates[i] : estimates[i];
        const OrientationError e = orientationError(estimate, reference[i]);
        if (total.empty()) r.scored_from_s = session.samples[i].t_s;
        r.scored_to_s = session.samples[i].t_s;
        total.push_back(e.total_rad * kDegPerRad);
        heading.push_back(e.heading_rad * kDegPerRad);
        inclination.push_back(e.inclination_rad * kDegPerRad);
        const EulerZyx a = eulerFromQuat(estimate);
        const EulerZyx b = eulerFromQuat(reference[i]);
        roll.push_back(wrapAngle(a.roll_rad - b.roll_rad) * kDegPerRad);
        pitch.push_back(wrapAngle(a.pitch_rad - b.pitch_rad) * kDegPerRad);
        yaw.push_back(wrapAngle(a.yaw_rad - b.yaw_rad) * kDegPerRad);
    }
    if (total.empty())
        throw NothingScored(nothingScoredReason(session, estimates, reference, options));
    r.samples = estimates.size();
    r.scored = total.size();
    r.heading_aligned = options.align_initial_heading;
    r.total_rmse_deg = rootMeanSquare(total);
    r.heading_rmse_deg = rootMeanSquare(heading);
    r.inclination_rmse_deg = rootMeanSquare(inclination);
    r.inclination_p99_deg = percentile(inclination, 0.99);
    r.inclination_max_deg = percentile(inclination, 1.0);
    r.roll_rmse_deg = rootMeanSquare(roll);
    r.pitch_rmse_deg = rootMeanSquare(pitch);
    r.yaw_rmse_deg = rootMeanSquare(yaw);
    return r;
}

const std::vector<Quat>& scoringReference(const Session& session, ReferenceChoice choice) {
    if (choice != ReferenceChoice::Reference && !session.truth.empty()) return session.truth;
    if (choice != ReferenceChoice::Truth && !session.reference.empty()) return session.reference;
    throw std::invalid_argument(choice == ReferenceChoice::Truth
                                    ? "the session has no true attitude to compare with"
                                : choice == ReferenceChoice::Reference
                                    ? "the session has no reference attitude to compare with"
                                    : "the session has neither a true nor a reference "
                                      "attitude to compare with");
}

std::vector<Quat>& scoringReference(Session& session, ReferenceChoice choice) {
    return const_cast<std::vector<Quat>&>(
        scoringReference(static_cast<const Session&>(session), choice));
}

EvaluationResult evaluate(AttitudeFilter& filter, const Session& session,
                          const EvaluationOptions& options) {
    const std::vector<Quat>& reference = scoringReference(session, options.reference);
    filter.reset();
    double seconds = 0.0;
    const std::vector<Quat> estimates = runFilter(filter, session.samples, &seconds);
    EvaluationResult r = scoreEstimates(estimates, reference, session, options);
    r.filter = filter.name();
    r.reference = &reference == &session.truth ? "truth" : "reference";
    r.rejections = filter.rejections();
    r.mag_delay_s = filter.magnetometerDelay_s();
    r.gyro_scale_correction = filter.gyroScaleCorrection();
    r.rejected = r.rejections.samplesRejected();
    r.filter_seconds = seconds;
    r.samples_per_second = seconds > 0.0 ? static_cast<double>(r.samples) / seconds : 0.0;
    return r;
}

EvaluationResult evaluate(AttitudeFilter& filter, const Session& session, ReferenceChoice choice) {
    EvaluationOptions options;
    options.reference = choice;
    return evaluate(filter, session, options);
}

}  // namespace imuwb
