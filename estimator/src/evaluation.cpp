// SPDX-License-Identifier: GPL-3.0-or-later
#include "imuwb/evaluation.h"

#include <chrono>
#include <cmath>
#include <numbers>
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

EvaluationResult scoreEstimates(const std::vector<Quat>& estimates,
                                const std::vector<Quat>& reference,
                                const std::vector<std::uint8_t>& scored) {
    if (estimates.size() != reference.size())
        throw std::invalid_argument("estimates and reference differ in length");
    std::vector<double> total, heading, inclination, roll, pitch, yaw;
    for (std::size_t i = 0; i < estimates.size(); ++i) {
        if (!scored.empty() && !scored[i]) continue;
        if (isMissing(reference[i]) || isMissing(estimates[i])) continue;
        const OrientationError e = orientationError(estimates[i], reference[i]);
        total.push_back(e.total_rad * kDegPerRad);
        heading.push_back(e.heading_rad * kDegPerRad);
        inclination.push_back(e.inclination_rad * kDegPerRad);
        const EulerZyx a = eulerFromQuat(estimates[i]);
        const EulerZyx b = eulerFromQuat(reference[i]);
        roll.push_back(wrapAngle(a.roll_rad - b.roll_rad) * kDegPerRad);
        pitch.push_back(wrapAngle(a.pitch_rad - b.pitch_rad) * kDegPerRad);
        yaw.push_back(wrapAngle(a.yaw_rad - b.yaw_rad) * kDegPerRad);
    }
    EvaluationResult r;
    r.samples = estimates.size();
    r.scored = total.size();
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

EvaluationResult evaluate(AttitudeFilter& filter, const Session& session, ReferenceChoice choice) {
    const std::vector<Quat>* reference = nullptr;
    if (choice != ReferenceChoice::Reference && !session.truth.empty()) reference = &session.truth;
    if (choice != ReferenceChoice::Truth && !reference && !session.reference.empty())
        reference = &session.reference;
    if (!reference) {
        throw std::invalid_argument(choice == ReferenceChoice::Truth
                                        ? "the session has no true attitude to compare with"
                                    : choice == ReferenceChoice::Reference
                                        ? "the session has no reference attitude to compare with"
                                        : "the session has neither a true nor a reference "
                                          "attitude to compare with");
    }
    filter.reset();
    double seconds = 0.0;
    const std::vector<Quat> estimates = runFilter(filter, session.samples, &seconds);
    EvaluationResult r = scoreEstimates(estimates, *reference, session.scored);
    r.filter = filter.name();
    r.rejections = filter.rejections();
    r.rejected = r.rejections.samplesRejected();
    r.filter_seconds = seconds;
    r.samples_per_second = seconds > 0.0 ? static_cast<double>(r.samples) / seconds : 0.0;
    return r;
}

}  // namespace imuwb
