// SPDX-License-Identifier: GPL-3.0-or-later
#include "imuwb/wizard/wizard_result.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "imuwb/flightlog/flight_log_session.h"
#include "imuwb/io/calibration_json.h"
#include "imuwb/wizard/counted.h"

namespace imuwb::wizard {

namespace {
void addSource(calib::CalibrationSource& source, const std::vector<ImuSample>& samples) {
    if (samples.empty()) return;
    source.samples += samples.size();
    if (source.t_end_s <= source.t_begin_s) source.t_begin_s = samples.front().t_s;
    source.t_end_s = samples.back().t_s;
}
// An angle smaller than its own sigma is not determined by the turns that were made.
void noteUnresolvedMisalignment(const calib::GyroScaleFit& fit, std::vector<std::string>& notes) {
    int unresolved = 0;
    double worst_sigma_deg = 0.0;
    for (int i = 0; i < 6; ++i)
        if (fit.misalignment_sigma_rad(i) >= std::abs(fit.misalignment_rad(i))) {
            ++unresolved;
            worst_sigma_deg = std::max(worst_sigma_deg, fit.misalignment_sigma_rad(i) / kRadPerDeg);
        }
    if (unresolved == 0) return;
    char text[256];
    std::snprintf(text, sizeof text,
                  "gyro misalignment: %d of 6 angles are smaller than their sigma (up to %.2f "
                  "deg), so the turns between poses do not resolve them; turn the board about "
                  "each of its axes, both ways, between poses",
                  unresolved, worst_sigma_deg);
    notes.push_back(text);
}

// `section` was fitted to readings `by` had corrected (each parameter once).
void markCorrected(WizardResult& result, const char* section, const std::vector<std::string>& by) {
    if (!by.empty()) flightlog::mergeCorrections(result.fitted_on_corrected_log[section], by);
}

}  // namespace

WizardResult finishCalibration(const MagnetometerStep& magnetometer,
                               const AccelerometerStep& accelerometer,
                               const GyroscopeStep& gyroscope,
                               const calib::CalibrationProfile& base, const std::string& board,
                               const TemperatureStep& temperature, const StepReadings& fed_by) {
    WizardResult result;
    result.profile = base;
    auto run = [&](const std::vector<ImuSample>& samples, const calib::CalibrationRequest& request,
                   const char* step) -> std::optional<calib::CalibrationRun> {
        try {
            calib::CalibrationRun r = calib::runCalibration(samples, request, result.profile);
            result.profile = r.profile;
            addSource(result.profile.source, samples);
            if (!r.magnetometer_alignment_skipped.empty())
                result.notes.push_back(std::string(step) + ": magnetometer alignment not fitted: " +
                                       r.magnetometer_alignment_skipped);
            if (!r.gyroscope_scale_skipped.empty() && request.still_intervals)
                result.notes.push_back(std::string(step) +
                                       ": gyro scale not fitted: " + r.gyroscope_scale_skipped);
            // The base's thermal gyro curve corrects every sample with a temperature
            // (calibration_run.h): moved to this bias, or why it could not be.
            if (const auto& shift = r.thermal_gyro_shift_radps) {
                char text[200];
                std::snprintf(text, sizeof text,
                              ": the thermal gyro curve kept moved by (%.3f, %.3f, %.3f) deg/s to "
                              "this bias at %.1f deg C",
                              shift->x() / kRadPerDeg, shift->y() / kRadPerDeg,
                              shift->z() / kRadPerDeg, r.thermal_anchor_C);
                result.notes.push_back(step + std::string(text));
            } else if (r.thermal_gyro_not_anchored) {
                result.notes.push_back(
                    std::string(step) +
                    ": the thermal gyro curve kept sets the bias of every sample with a "
                    "temperature, and these samples have none: it was not moved to this bias");
            }
            return r;
        } catch (const calib::CalibrationRefused& e) {
            result.notes.push_back(std::string(step) + ": " + e.what());
            return std::nullopt;
        }
    };
    result.profile.source = {};
    result.profile.source.file = "imu-workbench calibration wizard";
    if (const auto& fit = accelerometer.fit()) {
        // The step's own fit, as it showed it: refitting here from a fresh still detection
        // took other intervals (a pose held too briefly, the moment before Next) and replaced
        // a 9-parameter fit by a worse 6-parameter one, silently. The gyro's bias, scale and
        // misalignment come from the same poses and the turns between them.
        result.profile.accelerometer = fit->calibration;
        calib::CalibrationRequest request;
        request.gyroscope = true;
        request.still_intervals.emplace();
        for (const AccelerometerPose& p : accelerometer.poses())
            request.still_intervals->push_back(p.still);
        result.accelerometer = run(accelerometer.samples(), request, "accelerometer");
        if (result.accelerometer) result.accelerometer->accelerometer = *fit;
        markCorrected(result, "accelerometer", fed_by.accelerometer.of("accelerometer"));
        if (result.accelerometer)
            markCorrected(result, "gyroscope", fed_by.accelerometer.of("gyroscope"));
        char text[160];
        std::snprintf(text, sizeof text, "%d parameters by AICc, residual %.2f mg RMS",
                      fit->quality.parameters, fit->quality.residual_rms_mg);
        result.notes.push_back("accelerometer: the step's fit, " +
                               counted(fit->quality.poses, "pose") + ", " + text);
        if (result.accelerometer && result.accelerometer->gyroscope_scale)
            noteUnresolvedMisalignment(*result.accelerometer->gyroscope_scale, result.notes);
    } else {
        result.notes.push_back("accelerometer: step not done, kept from the base profile");
    }
    if (magnetometer.fit()) {
        calib::CalibrationRequest request;
        request.magnetometer = true;
        result.magnetometer = run(magnetometer.samples(), request, "magnetometer");
        if (result.magnetometer)
            markCorrected(result, "magnetometer", fed_by.magnetometer.of("magnetometer"));
    } else {
        result.notes.push_back("magnetometer: step not done, kept from the base profile");
    }
    if (gyroscope.done()) {
        calib::CalibrationRequest request;
        request.gyroscope = true;
        result.gyroscope = run(gyroscope.samples(), request, "gyro");
        if (result.gyroscope) markCorrected(result, "gyroscope", fed_by.gyroscope.of("gyroscope"));
        if (!gyroscope.noiseModelForProfile())
            result.notes.push_back(
                "gyro: the still recording is shorter than ten minutes, so the profile has no "
                "noise model (the filter keeps its own)");
    } else {
        result.notes.push_back(
            "gyro: still recording not done, bias kept from the poses or "
            "the base profile");
    }
    if (const auto& fit = temperature.fit()) {
        // The step's own fit, as it showed it.
        result.thermal = *fit;
        result.profile.thermal = fit->calibration;
        addSource(result.profile.source, temperature.samples());
        markCorrected(result, "thermal", fed_by.temperature.of("thermal"));
        char text[200];
        std::snprintf(text, sizeof text,
                      "temperature: bias against temperature over %.1f to %.1f deg C from %zu "
                      "still samples in %zu bins",
                      fit->calibration.min_C, fit->calibration.max_C, fit->quality.still_samples,
                      fit->quality.bins);
        result.notes.push_back(text);
    } else if (!temperature.refusal().empty()) {
        result.notes.push_back("temperature: " + temperature.refusal());
    }
    if (!result.accelerometer && !result.magnetometer && !result.gyroscope && !result.thermal)
        throw calib::CalibrationRefused("no step has data to fit: do at least one step");
    result.profile.board = board;
    result.profile.created_utc = io::utcNowIso8601();
    return result;
}

}  // namespace imuwb::wizard
