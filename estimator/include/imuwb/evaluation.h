// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Runs a filter over a session and scores it against the session's truth or reference
// attitude with the BROAD definitions (orientation_error.h).

#include <string>
#include <vector>

#include "imuwb/attitude_filter.h"

namespace imuwb {

enum class ReferenceChoice { Automatic, Truth, Reference };

struct EvaluationResult {
    std::string filter;
    double total_rmse_deg = 0.0;
    double heading_rmse_deg = 0.0;
    double inclination_rmse_deg = 0.0;
    double inclination_p99_deg = 0.0;
    double inclination_max_deg = 0.0;
    double roll_rmse_deg = 0.0;
    double pitch_rmse_deg = 0.0;
    double yaw_rmse_deg = 0.0;
    std::size_t samples = 0;   // samples fed to the filter
    std::size_t scored = 0;    // samples with a valid reference inside the scored part
    std::size_t rejected = 0;  // samples the filter rejected (RejectionCounts::samplesRejected)
    RejectionCounts rejections;
    double filter_seconds = 0.0;      // wall time spent inside the filter
    double samples_per_second = 0.0;  // samples / filter_seconds
};

// The attitude a filter produced for each sample (missingAttitude() before initialisation or
// for a rejected sample).
std::vector<Quat> runFilter(AttitudeFilter& filter, const std::vector<ImuSample>& samples,
                            double* filter_seconds = nullptr);

// Throws std::invalid_argument when the session has no attitude to compare with.
EvaluationResult evaluate(AttitudeFilter& filter, const Session& session,
                          ReferenceChoice choice = ReferenceChoice::Automatic);

// Scores a list of estimates against a list of reference attitudes (same length).
EvaluationResult scoreEstimates(const std::vector<Quat>& estimates,
                                const std::vector<Quat>& reference,
                                const std::vector<std::uint8_t>& scored);

}  // namespace imuwb
