// SPDX-License-Identifier: GPL-3.0-or-later
#include "imuwb/calib/calibration_run.h"

namespace imuwb::calib {

namespace {

// With more than one fit in the run (`calibrate all`), a refusal names the fit it came from: a
// new user's walk read "only 3 distinct still poses" and had to guess which step said it.
template <class Fit>
auto refusalNamed(bool name_it, const char* fit_name, Fit fit) {
    try {
        return fit();
    } catch (const CalibrationRefused& e) {
        if (!name_it) throw;
        throw CalibrationRefused(std::string(fit_name) + ": " + e.what());
    }
}

// The mean temperature of the still samples that have one; nullopt when none has.
std::optional<double> stillTemperature_C(const std::vector<ImuSample>& samples,
                                         const std::vector<StillInterval>& still) {
    double sum = 0.0;
    std::size_t n = 0;
    for (const StillInterval& iv : still)
        for (std::size_t k = iv.first; k <= iv.last; ++k)
            if (samples[k].hasTemperature()) {
                sum += samples[k].temp_C;
                ++n;
            }
    if (n == 0) return std::nullopt;
    return sum / static_cast<double>(n);
}

// Moves the thermal gyro curve so that it gives the fitted bias at the still samples'
// temperature (CalibrationRun::thermal_gyro_shift_radps): c0 += b_fit - curve(T).
void anchorThermalGyroCurve(CalibrationRun& run, const std::vector<ImuSample>& samples,
                            const std::vector<StillInterval>& still) {
    ThermalCalibration& thermal = *run.profile.thermal;
    const std::optional<double> t_C = stillTemperature_C(samples, still);
    if (!t_C) {
        run.thermal_gyro_not_anchored = true;
        return;
    }
    const Vec3 shift = run.profile.gyroscope->bias_radps - thermal.gyroBias(*t_C);
    for (int axis = 0; axis < 3; ++axis) thermal.gyro_radps[axis].coefficients(0) += shift(axis);
    run.thermal_gyro_shift_radps = shift;
    run.thermal_anchor_C = *t_C;
}

}  // namespace

CalibrationRun runCalibration(const std::vector<ImuSample>& samples,
                              const CalibrationRequest& request, const CalibrationProfile& base) {
    CalibrationRun run;
    run.profile = base;
    if (samples.empty()) throw CalibrationRefused("the session has no samples");
    const StillDetection detection = detectStill(samples);
    const std::vector<StillInterval>& still =
        request.still_intervals ? *request.still_intervals : detection.intervals;
    for (const StillInterval& iv : still)
        if (iv.first > iv.last || iv.last >= samples.size())
            throw CalibrationRefused("a given still interval (samples " + std::to_string(iv.first) +
                                     ".." + std::to_string(iv.last) + ") lies outside the " +
                                     std::to_string(samples.size()) + " samples");
    run.still_intervals = still.size();
    run.turn_on_bias_radps = detection.turn_on_bias_radps;
    const bool name_it = request.accelerometer + request.magnetometer + request.gyroscope > 1;

    if (request.accelerometer) {
        run.accelerometer =
            refusalNamed(name_it, "the accelerometer fit", [&] { return fitAccelerometer(still); });
        run.profile.accelerometer = run.accelerometer->calibration;
    }
    const std::optional<AccelerometerCalibration>& accelerometer = run.profile.accelerometer;
    const char* no_accelerometer =
        "needs an accelerometer calibration (fit it in the same run, or give a profile that has "
        "one)";

    if (request.magnetometer) {
        std::vector<Vec3> mag;
        mag.reserve(samples.size());
        for (const ImuSample& s : samples)
            if (s.hasMagnetometerReading()) mag.push_back(s.mag_uT);
        run.magnetometer =
            refusalNamed(name_it, "the magnetometer fit", [&] { return fitMagnetometer(mag); });
        run.passed = run.magnetometer->quality.passed;
        MagnetometerCalibration m = run.magnetometer->calibration;
        if (base.magnetometer) {
            m.alignment_rad = base.magnetometer->alignment_rad;
            m.alignment_sigma_rad = base.magnetometer->alignment_sigma_rad;
        }
        if (accelerometer) {
            try {
                MagnetometerAlignmentOptions options;
                if (base.gyroscope)
                    options.gyro_bias_radps = base.gyroscope->bias_radps;
                else if (detection.turn_on_bias_radps)
                    options.gyro_bias_radps = *detection.turn_on_bias_radps;
                run.magnetometer_alignment =
                    fitMagnetometerAlignment(samples, m, *accelerometer, options);
                m.alignment_rad = run.magnetometer_alignment->alignment_rad;
                m.alignment_sigma_rad = run.magnetometer_alignment->alignment_sigma_rad;
            } catch (const CalibrationRefused& e) {
                run.magnetometer_alignment_skipped = e.what();
            }
        } else {
            run.magnetometer_alignment_skipped = no_accelerometer;
        }
        run.profile.magnetometer = m;
    }

    if (request.gyroscope) {
        run.gyroscope = refusalNamed(name_it, "the gyro fit", [&] {
            return fitGyroBias(samples, still, request.gyro_noise_min_seconds);
        });
        GyroCalibration g = run.gyroscope->calibration;
        if (base.gyroscope) {
            g.scale = base.gyroscope->scale;
            g.scale_sigma = base.gyroscope->scale_sigma;
            g.misalignment_rad = base.gyroscope->misalignment_rad;
            g.misalignment_sigma_rad = base.gyroscope->misalignment_sigma_rad;
        }
        if (accelerometer) {
            try {
                run.gyroscope_scale = fitGyroScale(samples, still, *accelerometer);
                g.scale = run.gyroscope_scale->scale;
                g.scale_sigma = run.gyroscope_scale->scale_sigma;
                g.misalignment_rad = run.gyroscope_scale->misalignment_rad;
                g.misalignment_sigma_rad = run.gyroscope_scale->misalignment_sigma_rad;
            } catch (const CalibrationRefused& e) {
                run.gyroscope_scale_skipped = e.what();
            }
        } else {
            run.gyroscope_scale_skipped = no_accelerometer;
        }
        run.profile.gyroscope = g;
        if (const auto noise = run.gyroscope->noiseCalibration())
            run.profile.gyroscope_noise = noise;
        if (run.profile.thermal && run.profile.thermal->has_gyro)
            anchorThermalGyroCurve(run, samples, still);
    }

    // A sigma of zero is a value never fitted (a default or a value taken over unfitted).
    if (request.accelerometer) {
        const CalibrationProfile& p = run.profile;
        if (!run.magnetometer_alignment && p.magnetometer &&
            !p.magnetometer->alignment_sigma_rad.isZero())
            run.fitted_to_replaced_accelerometer.push_back("magnetometer's alignment");
        if (!run.gyroscope_scale && p.gyroscope && !p.gyroscope->scale_sigma.isZero())
            run.fitted_to_replaced_accelerometer.push_back("gyroscope's scale and misalignment");
    }
    return run;
}

}  // namespace imuwb::calib
