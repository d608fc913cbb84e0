// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Magnetometer hard- and soft-iron calibration (model in calibration_profile.h):
//   m_cal = W (m_raw - b), |m_cal| = B for every sample.
// W and B are only determined up to a common factor; the fit reports W with det(W) = 1, so B
// is the geometric-mean radius of the raw ellipsoid.
// Fit: Ceres, residual r_i = |W' (m_i - b)| - 1 with W' = W / B (dimensionless: a fraction of
// the field), Huber loss with delta 0.05 (5 % of the field), so that a few disturbed samples
// cannot pull the fit; then samples beyond max(5 robust sigmas, 2 %) are dropped and the fit
// redone. Standard deviations from ceres::Covariance, scaled by the residual variance; where
// the samples cover less than bootstrap_below_coverage_percent of the sphere, a parametric
// bootstrap corrects the estimate's bias and gives the sigmas. Data that cannot determine the
// ellipsoid (a board not turned, turned about one axis, or through too little of the sphere)
// are refused before any fit, naming what is missing.

#include <stdexcept>
#include <string>
#include <vector>

#include "imuwb/calib/calibration_profile.h"
#include "imuwb/calib/calibration_refused.h"
#include "imuwb/calib/sphere_coverage.h"

namespace imuwb::calib {

struct MagnetometerFitOptions {
    std::size_t min_samples = 100;
    double min_coverage_percent = 25.0;  // of the 100 equal-area cells
    // Cells of about 1 deg, one sample each. ArduPilot keeps samples 6 deg apart; on the
    // wizard's 85 s tumble that fits about 310 samples and leaves the hard iron's sigma at
    // 0.06-0.09 % of the field; 1 deg fits about 1700, 0.03 %, in 5 ms (docs/calibration.md).
    double thinning_angle_rad = 0.0175;
    double huber_delta = 0.05;      // fraction of the field
    double holdout_fraction = 0.2;  // every 5th kept sample is held out
    double min_field_uT = 15.0, max_field_uT = 100.0;
    // Below this coverage the estimate is bias-corrected and its sigmas come from a parametric
    // bootstrap of this many refits (magnetometer_fit.cpp); above it the covariance is honest
    // (bench/magnetometer_sigma_coverage, docs/calibration.md). 0 runs: the covariance always.
    double bootstrap_below_coverage_percent = 60.0;
    int bootstrap_runs = 30;
};

struct MagnetometerQuality {
    std::size_t samples_in = 0, samples_used = 0, samples_held_out = 0;
    std::size_t samples_rejected = 0;  // outliers beyond max(5 robust sigmas, 2 % of the field)
    // Readings dropped before the fit, more than 5 times the cloud's median distance from its
    // median (over the places the readings visit, not the readings: a long rest does not set
    // it): a glitch would set the centroid and the coverage by itself. Over a tenth is refused.
    std::size_t samples_far_off = 0;
    double residual_rms_pct = 0.0;         // of the field, on the samples used
    double holdout_rms_pct = 0.0;          // on the held-out samples
    double coverage_percent = 0.0;         // cells hit, of 100
    double motioncal_gaps = 0.0;           // MotionCal's figure, < 15 to pass
    double motioncal_variance_pct = 0.0;   // std of |m_cal| / B in percent, < 4.5
    double motioncal_wobble_pct = 0.0;     // centre of the calibrated cloud (sphere fit), < 4
    double motioncal_fit_error_pct = 0.0;  // residual RMS in percent, < 5
    double condition_number = 0.0;         // of J^T J at the solution, columns scaled to unit norm
    std::string loss = "huber(0.05)";
    std::string uncertainty = "covariance";  // or "bootstrap (N runs, bias-corrected)"
    std::vector<std::string> gaps;           // "no samples with the -Z axis ..."
    bool passed = false;
    std::string verdict;  // which thresholds failed, or "pass"
};

struct MagnetometerFit {
    MagnetometerCalibration calibration;
    MagnetometerQuality quality;
};

// Throws CalibrationRefused for NaN input, too few samples, a field outside 15-100 uT, too
// little coverage (with the missing axes named), or a fit that does not converge.
MagnetometerFit fitMagnetometer(const std::vector<Vec3>& raw_uT,
                                const MagnetometerFitOptions& options = {});

}  // namespace imuwb::calib
