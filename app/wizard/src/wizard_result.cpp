// SPDX-License-Identifier: GPL-3.0-or-later
#include "imuwb/wizard/wizard_result.h"

#include "imuwb/io/calibration_json.h"

namespace imuwb::wizard {

namespace {
void addSource(calib::CalibrationSource& source, const std::vector<ImuSample>& samples) {
    if (samples.empty()) return;
    source.samples += samples.size();
    if (source.t_end_s <= source.t_begin_s) source.t_begin_s = samples.front().t_s;
    source.t_end_s = samples.back().t_s;
}
}  // namespace

WizardResult finishCalibration(const MagnetometerStep& magnetometer,
                               const AccelerometerStep& accelerometer,
                               const GyroscopeStep& gyroscope,
                               const calib::CalibrationProfile& base, const std::string& board) {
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
            if (!r.gyroscope_scale_skipped.empty() && request.accelerometer)
                result.notes.push_back(std::string(step) +
                                       ": gyro scale not fitted: " + r.gyroscope_scale_skipped);
            return r;
        } catch (const calib::CalibrationRefused& e) {
            result.notes.push_back(std::string(step) + ": " + e.what());
            return std::nullopt;
        }
    };
    result.profile.source = {};
    result.profile.source.file = "imu-workbench calibration wizard";
    if (accelerometer.fit()) {
        calib::CalibrationRequest request;
        request.accelerometer = request.gyroscope = true;
        result.accelerometer = run(accelerometer.samples(), request, "accelerometer");
    } else {
        result.notes.push_back("accelerometer: step not done, kept from the base profile");
    }
    if (magnetometer.fit()) {
        calib::CalibrationRequest request;
        request.magnetometer = true;
        result.magnetometer = run(magnetometer.samples(), request, "magnetometer");
    } else {
        result.notes.push_back("magnetometer: step not done, kept from the base profile");
    }
    if (gyroscope.done()) {
        calib::CalibrationRequest request;
        request.gyroscope = true;
        result.gyroscope = run(gyroscope.samples(), request, "gyro");
        if (!gyroscope.noiseModelForProfile())
            result.notes.push_back(
                "gyro: the still recording is shorter than ten minutes, so the profile has no "
                "noise model (the filter keeps its own)");
    } else {
        result.notes.push_back(
            "gyro: still recording not done, bias kept from the poses or "
            "the base profile");
    }
    if (!result.accelerometer && !result.magnetometer && !result.gyroscope)
        throw calib::CalibrationRefused("no step has data to fit: do at least one step");
    result.profile.board = board;
    result.profile.created_utc = io::utcNowIso8601();
    return result;
}

}  // namespace imuwb::wizard
