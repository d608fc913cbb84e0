// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Runs a filter over a session and scores it against the session's truth or reference
// attitude with the BROAD definitions (orientation_error.h).

#include <limits>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "imuwb/attitude_filter.h"

namespace imuwb {

enum class ReferenceChoice { Automatic, Truth, Reference };

struct EvaluationOptions {
    ReferenceChoice reference = ReferenceChoice::Automatic;
    // Only samples with from_s <= t_s <= to_s are scored (the filter still sees them all).
    double from_s = -std::numeric_limits<double>::infinity();
    double to_s = std::numeric_limits<double>::infinity();
    // A 6D filter has no absolute heading: turn the estimates about the earth's vertical so
    // that their heading equals the reference's at the first scored sample.
    bool align_initial_heading = false;
};

// Nothing could be scored (no sample in the scored part has both an estimate and a reference).
class NothingScored : public std::invalid_argument {
  public:
    using std::invalid_argument::invalid_argument;
};

struct EvaluationResult {
    std::string filter;
    std::string reference;  // what it was scored against: "truth" or "reference"
    double scored_from_s = 0.0, scored_to_s = 0.0;  // t_s of the first and last scored sample
    bool heading_aligned = false;                   // EvaluationOptions::align_initial_heading
    // The scored attitudes were taken this much later than their own time stamps [s]
    // (reference_alignment.h; 0: as recorded).
    double reference_offset_s = 0.0;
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
    // The magnetometer's delay the filter found or was given at the end (attitude_filter.h).
    std::optional<double> mag_delay_s;
    // The gyro's scale correction per axis the filter found at the end (attitude_filter.h).
    std::optional<Vec3> gyro_scale_correction;
    double filter_seconds = 0.0;      // wall time spent inside the filter
    double samples_per_second = 0.0;  // samples / filter_seconds
};

// The attitude a filter produced for each sample (missingAttitude() before initialisation or
// for a rejected sample).
std::vector<Quat> runFilter(AttitudeFilter& filter, const std::vector<ImuSample>& samples,
                            double* filter_seconds = nullptr);

// The attitude list a choice scores against; throws std::invalid_argument naming what is
// missing when the session has none.
const std::vector<Quat>& scoringReference(const Session& session, ReferenceChoice choice);
std::vector<Quat>& scoringReference(Session& session, ReferenceChoice choice);

// Throws std::invalid_argument when the session has no attitude to compare with, NothingScored
// (with the reason) when no sample could be scored.
EvaluationResult evaluate(AttitudeFilter& filter, const Session& session,
                          const EvaluationOptions& options);
EvaluationResult evaluate(AttitudeFilter& filter, const Session& session,
                          ReferenceChoice choice = ReferenceChoice::Automatic);

// Scores a list of estimates against a list of reference attitudes (both samples.size()
// long); throws NothingScored when no sample could be scored.
EvaluationResult scoreEstimates(const std::vector<Quat>& estimates,
                                const std::vector<Quat>& reference, const Session& session,
                                const EvaluationOptions& options);

}  // namespace imuwb
