// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// How two calibration profiles of the same board differ, in the units a user reads: this
// month's against last month's, or a fit (A) against a simulator's truth (B, the reference of
// every relative figure). A figure is present only when both profiles have the part it needs.
// The soft iron is compared at det W = 1 (W and B are determined only up to a common factor).
// The heading figure maps the earth's field through B's model to raw readings and back through
// A's, over attitudes with tilts up to max_tilt, and measures the heading of the result with
// the true tilt (so it is the magnetometer calibration's own heading error, not the
// accelerometer's).

#include <optional>

#include "imuwb/calib/calibration_profile.h"

namespace imuwb::calib {

struct HeadingCheckOptions {
    double dip_rad = 1.0471975511965976;  // 60 deg
    double max_tilt_rad = 1.0471975511965976;
    double grid_step_rad = 0.0872664625997165;  // 5 deg in roll, pitch and yaw
};

struct ProfileComparison {
    std::optional<double> mag_hard_iron_err_pct_field;
    std::optional<double> mag_soft_iron_max_err_pct;
    std::optional<double> mag_field_norm_err_pct;
    std::optional<double> mag_alignment_err_deg;
    std::optional<double> mag_heading_err_rms_deg;
    std::optional<double> mag_heading_err_max_deg;
    std::optional<double> accel_bias_max_err_mg;
    std::optional<double> accel_scale_max_err_pct;
    std::optional<double> accel_misalignment_max_err_deg;
    std::optional<double> gyro_bias_max_err_dps;
    std::optional<double> gyro_scale_max_err_pct;
    std::optional<double> gyro_misalignment_max_err_deg;
    std::optional<double> gyro_white_noise_max_err_pct;
    std::optional<double> gyro_gm_sigma_max_err_pct;
    std::optional<double> gyro_beta_max_err_pct;
};

ProfileComparison compareProfiles(const CalibrationProfile& a, const CalibrationProfile& b,
                                  const HeadingCheckOptions& heading = {});

// The heading error (rad) of magnetometer calibration `a` when the truth is `b`: RMS and max
// over the attitude grid.
struct HeadingError {
    double rms_rad = 0.0, max_rad = 0.0;
    std::size_t attitudes = 0;
};
HeadingError magnetometerHeadingError(const MagnetometerCalibration& a,
                                      const MagnetometerCalibration& b,
                                      const HeadingCheckOptions& options = {});

}  // namespace imuwb::calib
