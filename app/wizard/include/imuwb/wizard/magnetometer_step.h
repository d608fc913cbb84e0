// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// The calibration wizard's magnetometer step, without widgets: it keeps the raw samples of a
// tumble (decimated in time to 50 Hz), the coverage of the sphere of field
// directions, and refits hard and soft iron (magnetometer_fit.h) once per second of data, so
// the user sees the fit and its quality improve while turning the board.

#include <optional>
#include <string>
#include <vector>

#include "imuwb/calib/magnetometer_fit.h"

namespace imuwb::wizard {

struct MagnetometerStepOptions {
    double coverage_goal_percent = 70.0;  // of the 100 equal-area cells
    // The largest standard deviation of the hard iron, in % of the field: a third of the
    // 0.3 % accuracy target, so that the step does not end on a fit that meets the target only
    // by luck (a noisy sensor needs more turning for the same precision).
    double hard_iron_sigma_goal_pct = 0.1;
    double refit_interval_s = 1.0;  // of sample time
    // One sample per interval, whatever it reads. Keeping a sample when the field had moved
    // some distance from the last one kept picks, while the board rests, the samples whose
    // noise is largest: that raised the residual from 0.62 to 0.71 % of the field.
    double keep_interval_s = 0.02;
    std::size_t max_samples = 20000;  // beyond: every second one is dropped
};

class MagnetometerStep {
  public:
    explicit MagnetometerStep(const MagnetometerStepOptions& options = {});
    // Raw samples, as decoded (no calibration applied); non-finite ones are skipped, and so
    // are samples not later than the last one taken (a replay played over again) and those
    // without a reading (a zero field, imu_sample.h: counted for the hints).
    void add(const std::vector<ImuSample>& raw);
    void clear();

    const std::vector<ImuSample>& samples() const { return kept_; }
    // Directions of the field corrected by the current fit (before the first fit, the raw
    // directions).
    const calib::SphereCoverage& coverage() const { return coverage_; }
    // The kept samples corrected by the current fit and divided by the field, so a good fit
    // puts them on the unit sphere (before the first fit: raw, divided by their mean norm).
    std::vector<Vec3> correctedPoints() const;
    // 0..1 toward the coverage goal.
    double progress() const;
    // The last successful refit, and why the last attempt failed ("" when it did not).
    const std::optional<calib::MagnetometerFit>& fit() const { return fit_; }
    const std::string& refusal() const { return refusal_; }
    // What to do next, for the user: turn which axis where, or that the step is done.
    std::vector<std::string> hints() const;
    // The largest hard-iron standard deviation of the current fit in % of the field; empty
    // before a fit, or when its covariance could not be computed.
    std::optional<double> hardIronSigmaPercent() const;
    bool precise() const;
    // The coverage goal is reached, the fit passes its quality gate and is precise.
    bool done() const;
    const MagnetometerStepOptions& options() const { return options_; }

  private:
    void refit();
    void updateCoverage();
    // m_cal / B = (W / B) (m - centre) for the current fit or the range estimate.
    std::pair<Vec3, Eigen::Matrix3d> normalisation() const;
    MagnetometerStepOptions options_;
    std::vector<ImuSample> kept_;
    calib::SphereCoverage coverage_;
    std::optional<calib::MagnetometerFit> fit_;
    std::string refusal_;
    double last_fit_t_ = -1e300, last_coverage_t_ = -1e300;
    std::size_t without_reading_ = 0;  // samples with a zero field (imu_sample.h), not kept
};

}  // namespace imuwb::wizard
