// SPDX-License-Identifier: GPL-3.0-or-later
#include <cstdio>
#include <filesystem>
#include <numbers>
#include <optional>

#include "cli_support.h"
#include "commands.h"
#include "imuwb/calib/accelerometer_fit.h"
#include "imuwb/calib/gyro_bias_fit.h"
#include "imuwb/calib/magnetometer_fit.h"
#include "imuwb/io/calibration_json.h"
#include "imuwb/io/session_loader.h"

namespace imuwb::cli {

namespace {

using Json = nlohmann::ordered_json;

constexpr double kDegPerRad = 180.0 / std::numbers::pi;

Json magnetometerQualityJson(const calib::MagnetometerQuality& q) {
    return Json{{"samples_in", q.samples_in},
                {"samples_used", q.samples_used},
                {"samples_held_out", q.samples_held_out},
                {"loss", q.loss},
                {"residual_rms_pct_field", q.residual_rms_pct},
                {"holdout_rms_pct_field", q.holdout_rms_pct},
                {"coverage_pct", q.coverage_percent},
                {"motioncal_gaps", q.motioncal_gaps},
                {"motioncal_variance_pct", q.motioncal_variance_pct},
                {"motioncal_wobble_pct", q.motioncal_wobble_pct},
                {"motioncal_fit_error_pct", q.motioncal_fit_error_pct},
                {"condition_number", q.condition_number},
                {"gaps", q.gaps},
                {"passed", q.passed},
                {"verdict", q.verdict}};
}

Json accelerometerQualityJson(const calib::AccelerometerQuality& q) {
    return Json{{"poses", q.poses},
                {"parameters", q.parameters},
                {"aic_6", q.aic_6},
                {"aic_9", q.aic_9},
                {"model_choice", "AIC"},
                {"residual_rms_mg", q.residual_rms_mg},
                {"condition_number", q.condition_number},
                {"gaps", q.gaps}};
}

Json gyroQualityJson(const calib::GyroBiasFit& fit, double dt_s) {
    Json q{{"still_samples", fit.still_samples}, {"still_seconds", fit.still_seconds}};
    if (fit.noise) {
        Json axes = Json::array();
        for (const calib::GyroNoiseModel& m : *fit.noise)
            axes.push_back(
                {{"white_noise_radps_sqrthz", m.white_noise_radps_sqrthz},
                 {"bias_instability_radps", m.bias_instability_radps},
                 {"rate_random_walk_radps_sqrts", m.rate_random_walk_radps_sqrts},
                 {"gauss_markov_sigma_radps", m.gm_sigma_radps},
                 {"gauss_markov_beta_per_s", m.gm_beta_per_s},
                 {"fit_rms_log10_avar", m.fit_rms_log10},
                 {"ekf_continuous",
                  {{"gyro_noise_density_radps_sqrthz", m.white_noise_radps_sqrthz},
                   {"bias_driving_psd_radps2_per_hz", m.bias_driving_psd_radps2_per_hz()}}},
                 {"ekf_discrete",
                  {{"dt_s", dt_s},
                   {"gyro_noise_variance_radps2", m.discrete_white_variance(dt_s)},
                   {"bias_step_variance_radps2", m.discrete_bias_variance(dt_s)}}}});
        q["noise_per_axis"] = axes;
    } else {
        q["noise_per_axis"] = "not estimated: no still stretch of 600 s";
    }
    return q;
}

void printMagnetometer(const calib::MagnetometerFit& fit) {
    const calib::MagnetometerCalibration& c = fit.calibration;
    const calib::MagnetometerQuality& q = fit.quality;
    std::printf("magnetometer: %zu samples, %zu used after thinning, %zu held out (loss %s)\n",
                q.samples_in, q.samples_used, q.samples_held_out, q.loss.c_str());
    for (int i = 0; i < 3; ++i)
        std::printf("  hard iron %c   %9.3f +- %.3f uT\n", "xyz"[i], c.hard_iron_uT(i),
                    c.hard_iron_sigma_uT(i));
    for (int r = 0; r < 3; ++r)
        std::printf("  soft iron     %8.5f %8.5f %8.5f   (+- %.5f %.5f %.5f)\n", c.soft_iron(r, 0),
                    c.soft_iron(r, 1), c.soft_iron(r, 2), c.soft_iron_sigma(r, 0),
                    c.soft_iron_sigma(r, 1), c.soft_iron_sigma(r, 2));
    std::printf("  field         %9.3f +- %.3f uT\n", c.field_norm_uT, c.field_norm_sigma_uT);
    std::printf(
        "  residual %.2f %% of the field (hold-out %.2f %%), coverage %.0f %%, condition %.3g\n",
        q.residual_rms_pct, q.holdout_rms_pct, q.coverage_percent, q.condition_number);
    std::printf("  MotionCal: gaps %.2f, variance %.2f %%, wobble %.2f %%, fit error %.2f %%\n",
                q.motioncal_gaps, q.motioncal_variance_pct, q.motioncal_wobble_pct,
                q.motioncal_fit_error_pct);
    for (const auto& g : q.gaps) std::printf("  hint: %s\n", g.c_str());
    std::printf("  %s\n", q.verdict.c_str());
}

void printAccelerometer(const calib::AccelerometerFit& fit) {
    const calib::AccelerometerCalibration& c = fit.calibration;
    const calib::AccelerometerQuality& q = fit.quality;
    constexpr double mg = kStandardGravity_mps2 / 1000.0, deg = kDegPerRad;
    std::printf("accelerometer: %zu still poses, %d-parameter model by AIC (6: %.1f, 9: %.1f)\n",
                q.poses, q.parameters, q.aic_6, q.aic_9);
    for (int i = 0; i < 3; ++i)
        std::printf(
            "  %c: bias %8.3f +- %.3f mg   scale %.5f +- %.5f   misalignment %7.4f +- %.4f deg\n",
            "xyz"[i], c.bias_mps2(i) / mg, c.bias_sigma_mps2(i) / mg, c.scale(i), c.scale_sigma(i),
            c.misalignment_rad(i) * deg, c.misalignment_sigma_rad(i) * deg);
    std::printf("  residual %.3f mg RMS, condition %.3g\n", q.residual_rms_mg, q.condition_number);
    for (const auto& g : q.gaps) std::printf("  hint: %s\n", g.c_str());
}

}  // namespace

// Fits the calibration of the sensors named and writes the profile (calibration_json.h).
int runCalibrate(const ArgList& argv) {
    const Args args(argv, {"o", "output", "board"}, {"json"});
    if (args.positional().size() != 2) throw UsageError("expected the sensor (mag) and one INPUT");
    const std::string& sensor = args.positional()[0];
    const std::string& input = args.positional()[1];
    if (sensor != "mag" && sensor != "accel" && sensor != "gyro" && sensor != "all")
        throw UsageError("'" + sensor + "': calibrate mag, accel, gyro or all");
    const auto out = args.value("o") ? args.value("o") : args.value("output");
    if (!out) throw UsageError("missing -o PROFILE.json");

    const Session session = io::loadSession(input);
    calib::CalibrationProfile profile;
    profile.board =
        args.value("board", session.findMetadata("board") ? *session.findMetadata("board") : "");
    profile.created_utc = io::utcNowIso8601();
    profile.source = {std::filesystem::absolute(input).string(), session.samples.size(),
                      session.samples.front().t_s, session.samples.back().t_s};
    Json quality = Json::object();
    bool passed = true;
    std::optional<calib::MagnetometerFit> mag_fit;
    std::optional<calib::AccelerometerFit> acc_fit;
    if (sensor == "mag" || sensor == "all") {
        std::vector<Vec3> mag;
        mag.reserve(session.samples.size());
        for (const ImuSample& s : session.samples) mag.push_back(s.mag_uT);
        mag_fit = calib::fitMagnetometer(mag);
        profile.magnetometer = mag_fit->calibration;
        quality["magnetometer"] = magnetometerQualityJson(mag_fit->quality);
        passed = passed && mag_fit->quality.passed;
    }
    const std::vector<calib::StillInterval> still =
        sensor == "mag" ? std::vector<calib::StillInterval>{}
                        : calib::detectStillIntervals(session.samples);
    if (sensor == "accel" || sensor == "all") {
        acc_fit = calib::fitAccelerometer(still);
        profile.accelerometer = acc_fit->calibration;
        quality["accelerometer"] = accelerometerQualityJson(acc_fit->quality);
    }
    std::optional<calib::GyroBiasFit> gyro_fit;
    if (sensor == "gyro" || sensor == "all") {
        gyro_fit = calib::fitGyroBias(session.samples, still);
        profile.gyroscope = gyro_fit->calibration;
        const double dt = (session.samples.back().t_s - session.samples.front().t_s) /
                          static_cast<double>(std::max<std::size_t>(1, session.samples.size() - 1));
        quality["gyroscope"] = gyroQualityJson(*gyro_fit, dt);
    }
    const std::string invalid = calib::validationError(profile);
    if (!invalid.empty())
        throw std::runtime_error("the fit produced an invalid profile: " + invalid);
    Json j = io::calibrationToJson(profile);
    j["quality"] = quality;
    io::writeCalibrationJson(j, *out);

    if (args.flag("json")) {
        Json r{{"profile", *out}, {"passed", passed}, {"quality", quality}};
        if (mag_fit) {
            const Vec3& b = mag_fit->calibration.hard_iron_uT;
            const Vec3& bs = mag_fit->calibration.hard_iron_sigma_uT;
            r["hard_iron_uT"] = {b.x(), b.y(), b.z()};
            r["hard_iron_sigma_uT"] = {bs.x(), bs.y(), bs.z()};
            r["field_norm_uT"] = mag_fit->calibration.field_norm_uT;
        }
        std::printf("%s\n", r.dump().c_str());
    } else {
        if (mag_fit) printMagnetometer(*mag_fit);
        if (acc_fit) printAccelerometer(*acc_fit);
        if (gyro_fit) {
            const calib::GyroCalibration& g = gyro_fit->calibration;
            std::printf("gyroscope: %.1f s still (%zu samples)\n", gyro_fit->still_seconds,
                        gyro_fit->still_samples);
            for (int i = 0; i < 3; ++i)
                std::printf("  %c: bias %9.5f +- %.5f deg/s\n", "xyz"[i],
                            g.bias_radps(i) * kDegPerRad, g.bias_sigma_radps(i) * kDegPerRad);
            if (gyro_fit->noise)
                for (int i = 0; i < 3; ++i) {
                    const calib::GyroNoiseModel& m = (*gyro_fit->noise)[i];
                    std::printf(
                        "  %c: white %.3g rad/s/sqrt(Hz), Gauss-Markov sigma %.3g rad/s beta %.3g "
                        "1/s\n",
                        "xyz"[i], m.white_noise_radps_sqrthz, m.gm_sigma_radps, m.gm_beta_per_s);
                }
        }
        std::printf("wrote %s\n", out->c_str());
    }
    return passed ? 0 : 3;
}

}  // namespace imuwb::cli
