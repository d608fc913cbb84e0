// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Gyro and accelerometer bias against temperature, the way PX4 (TC_G*, TC_A*) and ArduPilot
// (INS_TCAL*) calibrate it (../shared/notes/thermal-calibration.md): from a still board that
// warms through a range, per axis a polynomial in d = T - T_ref of order 0..3, the order by AIC:
//   gyro:           b(T)      = c0 + c1 d + c2 d^2 + c3 d^3   [rad/s], the absolute bias
//   accelerometer:  delta(T)  = c1 d + c2 d^2 + c3 d^3        [m/s^2], the change of the bias
//                                                              from T_ref (a still board reads
//                                                              gravity too, so the constant is
//                                                              the six-pose fit's)
// T_ref is the middle of the range (PX4's process_sensor_caldata.py); T is clamped to the
// calibrated range where applied (both autopilots do). Method: the still samples (the
// accelerometer's windowed variance, still_detection.h) in 0.5 K bins, each bin's mean; Ceres
// fits every order with the bins weighted by their sample counts; sigmas from the covariance
// scaled by the residual variance.

#include <array>
#include <string>
#include <vector>

#include "imuwb/calib/calibration_profile.h"
#include "imuwb/calib/calibration_refused.h"

namespace imuwb::calib {

struct ThermalFitOptions {
    double min_span_K = 10.0;  // ArduPilot's TEMP_RANGE_MIN
    double bin_K = 0.5;
    std::size_t min_bin_samples = 20;
    double max_tilt_change_rad = 0.035;  // the board must stay in one orientation (2 deg)
};

struct ThermalAxisQuality {
    std::array<double, 4> aic{};  // by order 0..3
    double residual_rms = 0.0;    // of the bins, in the sensor's unit
};

struct ThermalQuality {
    std::size_t samples_in = 0, still_samples = 0, bins = 0;
    double span_K = 0.0;
    std::array<ThermalAxisQuality, 3> gyro, accel;
};

struct ThermalFit {
    ThermalCalibration calibration;
    ThermalQuality quality;
};

// Throws CalibrationRefused: no temperature in the session, a span under min_span_K, too few
// still bins, a board that changed orientation, NaN.
ThermalFit fitThermal(const std::vector<ImuSample>& samples, const ThermalFitOptions& options = {});

}  // namespace imuwb::calib
