// SPDX-License-Identifier: GPL-3.0-or-later
#include "calibration_report.h"

#include <cmath>
#include <cstdio>
#include <numbers>

namespace imuwb::cli {

namespace {

using Json = nlohmann::ordered_json;

constexpr double kDegPerRad = 180.0 / std::numbers::pi;

Json magnetometerQualityJson(const calib::MagnetometerQuality& q) {
    return Json{{"samples_in", q.samples_in},
                {"samples_used", q.samples_used},
                {"samples_held_out", q.samples_held_out},
                {"samples_rejected_as_outliers", q.samples_rejected},
                {"samples_far_off_dropped", q.samples_far_off},
                {"loss", q.loss},
                {"uncertainty", q.uncertainty},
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
                {"aic_6", std::isfinite(q.aic_6) ? Json(q.aic_6) : Json(nullptr)},
                {"aic_9", std::isfinite(q.aic_9) ? Json(q.aic_9) : Json(nullptr)},
                {"model_choice", "AICc"},
                {"residual_rms_mg", q.residual_rms_mg},
                {"condition_number", q.condition_number},
                {"gaps", q.gaps}};
}

Json vec(const Vec3& v) { return Json::array({v.x(), v.y(), v.z()}); }

Json gyroQualityJson(const calib::GyroBiasFit& fit, double dt_s) {
    Json q{{"still_samples", fit.still_samples}, {"still_seconds", fit.still_seconds}};
    if (fit.noise) {
        Json axes = Json::array();
        for (std::size_t axis = 0; axis < 3; ++axis) {
            const calib::GyroNoiseModel& m = (*fit.noise)[axis];
            Json check = "not done: the still stretch is shorter than ten correlation times";
            if (fit.beta_cross_check) {
                const calib::BiasAutocorrelationFit& a = (*fit.beta_cross_check)[axis];
                check = {{"method", "autocorrelation sigma^2 exp(-beta |tau|)"},
                         {"beta_per_s", a.beta_per_s},
                         {"sigma_radps", a.sigma_radps},
                         {"ratio_to_allan", a.beta_per_s / m.gm_beta_per_s},
                         {"cramer_rao_beta_sigma_per_s", a.beta_cramer_rao_sigma_per_s}};
            }
            Json likelihood = "not done: the still stretch holds too few blocks";
            if (fit.gauss_markov) {
                const calib::GaussMarkovLikelihoodFit& l = (*fit.gauss_markov)[axis];
                likelihood = {
                    {"method", "exact likelihood of the block-averaged rate (Kalman innovations)"},
                    {"sigma_radps", l.sigma_radps},
                    {"sigma_sigma_radps", l.sigma_sigma_radps},
                    {"beta_per_s", l.beta_per_s},
                    {"beta_interval_95_per_s", {l.beta_low_per_s, l.beta_high_per_s}},
                    {"beta_interval_closed", {l.beta_low_closed, l.beta_high_closed}},
                    {"white_noise_radps_sqrthz", l.white_noise_radps_sqrthz},
                    {"block_s", l.block_s},
                    {"blocks", l.blocks},
                    {"cramer_rao_beta_sigma_per_s", std::sqrt(2.0 * l.beta_per_s / l.record_s)}};
            }
            axes.push_back(
                {{"white_noise_radps_sqrthz", m.white_noise_radps_sqrthz},
                 {"bias_instability_radps", m.bias_instability_radps},
                 {"rate_random_walk_radps_sqrts", m.rate_random_walk_radps_sqrts},
                 {"allan_gauss_markov_sigma_radps", m.gm_sigma_radps},
                 {"allan_gauss_markov_beta_per_s", m.gm_beta_per_s},
                 {"allan_gauss_markov_beta_sigma_per_s", m.gm_beta_sigma},
                 {"allan_gauss_markov_resolved", m.gm_resolved},
                 {"gauss_markov_likelihood", likelihood},
                 {"fit_rms_log10_avar", m.fit_rms_log10},
                 {"ekf_continuous",
                  {{"gyro_noise_density_radps_sqrthz", m.white_noise_radps_sqrthz},
                   {"bias_driving_psd_radps2_per_hz", m.bias_driving_psd_radps2_per_hz()}}},
                 {"ekf_discrete",
                  {{"dt_s", dt_s},
                   {"gyro_noise_variance_radps2", m.discrete_white_variance(dt_s)},
                   {"bias_step_variance_radps2", m.discrete_bias_variance(dt_s)}}},
                 {"beta_cross_check", check}});
        }
        q["noise_per_axis"] = axes;
    } else {
        q["noise_per_axis"] = "not estimated: no still stretch of 600 s";
    }
    return q;
}

void printMagnetometer(const calib::MagnetometerFit& fit) {
    const calib::MagnetometerCalibration& c = fit.calibration;
    const calib::MagnetometerQuality& q = fit.quality;
    std::printf(
        "magnetometer: %zu samples, %zu used after thinning, %zu held out, %zu outliers dropped "
        "(loss %s)\n",
        q.samples_in, q.samples_used, q.samples_held_out, q.samples_rejected, q.loss.c_str());
    if (q.samples_far_off > 0)
        std::printf(
            "  %zu reading%s far off the field's sphere dropped first (a glitch on the line?)\n",
            q.samples_far_off, q.samples_far_off == 1 ? "" : "s");
    for (int i = 0; i < 3; ++i)
        std::printf("  hard iron %c   %9.3f +- %.3f uT\n", "xyz"[i], c.hard_iron_uT(i),
                    c.hard_iron_sigma_uT(i));
    for (int r = 0; r < 3; ++r)
        std::printf("  soft iron     %8.5f %8.5f %8.5f   (+- %.5f %.5f %.5f)\n", c.soft_iron(r, 0),
                    c.soft_iron(r, 1), c.soft_iron(r, 2), c.soft_iron_sigma(r, 0),
                    c.soft_iron_sigma(r, 1), c.soft_iron_sigma(r, 2));
    std::printf("  field         %9.3f +- %.3f uT\n", c.field_norm_uT, c.field_norm_sigma_uT);
    std::printf("  sigmas from the %s\n", q.uncertainty.c_str());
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
    if (std::isfinite(q.aic_9))
        std::printf(
            "accelerometer: %zu still poses, %d-parameter model by AICc (6: %.1f, 9: %.1f)\n",
            q.poses, q.parameters, q.aic_6, q.aic_9);
    else
        std::printf(
            "accelerometer: %zu still poses, 6-parameter model (no misalignment: 11 distinct "
            "poses are needed to fit it)\n",
            q.poses);
    for (int i = 0; i < 3; ++i) {
        std::printf("  %c: bias %8.3f +- %.3f mg   scale %.5f +- %.5f   ", "xyz"[i],
                    c.bias_mps2(i) / mg, c.bias_sigma_mps2(i) / mg, c.scale(i), c.scale_sigma(i));
        // The 6-parameter model holds it at 0: that is no measurement of it (+- 0.0000 read
        // as one).
        if (q.parameters == 9)
            std::printf("misalignment %7.4f +- %.4f deg\n", c.misalignment_rad(i) * deg,
                        c.misalignment_sigma_rad(i) * deg);
        else
            std::printf("misalignment not fitted\n");
    }
    std::printf("  residual %.3f mg RMS, condition %.3g\n", q.residual_rms_mg, q.condition_number);
    for (const auto& g : q.gaps) std::printf("  hint: %s\n", g.c_str());
}

Json alignmentQualityJson(const calib::MagnetometerAlignmentQuality& q) {
    return Json{{"method", "constant dip angle"},
                {"samples_in", q.samples_in},
                {"samples_used", q.samples_used},
                {"loss", q.loss},
                {"dip_deg", q.dip_deg},
                {"dip_sigma_deg", q.dip_sigma_deg},
                {"residual_rms_deg", q.residual_rms_deg},
                {"residual_unaligned_rms_deg", q.residual_unaligned_rms_deg},
                {"gravity_coverage_pct", q.gravity_coverage_pct},
                {"condition_number", q.condition_number}};
}

Json gyroScaleQualityJson(const calib::GyroScaleQuality& q) {
    return Json{{"method", "rotations between still poses (imu_tk)"},
                {"transitions", q.transitions},
                {"loss", q.loss},
                {"residual_rms_deg", q.residual_rms_deg},
                {"residual_uncalibrated_rms_deg", q.residual_uncalibrated_deg},
                {"rotation_per_axis_deg", vec(q.rotation_per_axis_deg)},
                {"condition_number", q.condition_number}};
}

void printGyro(const calib::CalibrationRun& run) {
    const calib::GyroBiasFit& fit = *run.gyroscope;
    const calib::GyroCalibration& g = *run.profile.gyroscope;
    std::printf("gyroscope: %.1f s still (%zu samples)\n", fit.still_seconds, fit.still_samples);
    if (run.turn_on_bias_radps)
        std::printf("  still detection: turn-on bias estimate (%.3f, %.3f, %.3f) deg/s\n",
                    run.turn_on_bias_radps->x() * kDegPerRad,
                    run.turn_on_bias_radps->y() * kDegPerRad,
                    run.turn_on_bias_radps->z() * kDegPerRad);
    for (int i = 0; i < 3; ++i)
        std::printf("  %c: bias %9.5f +- %.5f deg/s   scale %.5f +- %.5f\n", "xyz"[i],
                    g.bias_radps(i) * kDegPerRad, g.bias_sigma_radps(i) * kDegPerRad, g.scale(i),
                    g.scale_sigma(i));
    if (const auto& shift = run.thermal_gyro_shift_radps)
        std::printf(
            "  thermal: the gyro curve kept moved by (%.4f, %.4f, %.4f) deg/s to give this bias "
            "at %.1f deg C (its drift with temperature kept)\n",
            shift->x() * kDegPerRad, shift->y() * kDegPerRad, shift->z() * kDegPerRad,
            run.thermal_anchor_C);
    if (run.gyroscope_scale) {
        const calib::GyroScaleQuality& q = run.gyroscope_scale->quality;
        std::printf("  misalignment (T01 T02 T10 T12 T20 T21) deg:");
        for (int i = 0; i < 6; ++i) std::printf(" %.4f", g.misalignment_rad(i) * kDegPerRad);
        std::printf(
            "\n  from %zu turns between still poses: gravity residual %.3f deg (%.3f "
            "uncalibrated), condition %.3g\n",
            q.transitions, q.residual_rms_deg, q.residual_uncalibrated_deg, q.condition_number);
    } else {
        std::printf("  scale and misalignment not fitted: %s\n",
                    run.gyroscope_scale_skipped.c_str());
    }
    if (fit.noise)
        for (std::size_t i = 0; i < 3; ++i) {
            const calib::GyroNoiseModel& m = (*fit.noise)[i];
            if (fit.gauss_markov) {
                const calib::GaussMarkovLikelihoodFit& l = (*fit.gauss_markov)[i];
                std::printf(
                    "  %c: white %.3g rad/s/sqrt(Hz), Gauss-Markov sigma %.3g rad/s, beta %.3g "
                    "1/s, 95 %% interval %s%.3g .. %.3g%s (Allan fit: %.3g)",
                    "xyz"[i], m.white_noise_radps_sqrthz, l.sigma_radps, l.beta_per_s,
                    l.beta_low_closed ? "" : "<= ", l.beta_low_per_s, l.beta_high_per_s,
                    l.beta_high_closed ? "" : " or more, not resolved by this record",
                    m.gm_beta_per_s);
            } else {
                std::printf(
                    "  %c: white %.3g rad/s/sqrt(Hz), Gauss-Markov sigma %.3g rad/s, beta %.3g "
                    "+- %.2g 1/s (Allan fit)",
                    "xyz"[i], m.white_noise_radps_sqrthz, m.gm_sigma_radps, m.gm_beta_per_s,
                    m.gm_beta_sigma);
            }
            if (fit.beta_cross_check)
                std::printf(" (autocorrelation: %.3g)", (*fit.beta_cross_check)[i].beta_per_s);
            std::printf("\n");
        }
}

}  // namespace

Json calibrationQualityJson(const calib::CalibrationRun& run, double dt_s) {
    Json quality = Json::object();
    if (run.magnetometer) {
        quality["magnetometer"] = magnetometerQualityJson(run.magnetometer->quality);
        quality["magnetometer"]["alignment"] =
            run.magnetometer_alignment ? alignmentQualityJson(run.magnetometer_alignment->quality)
                                       : Json("not fitted: " + run.magnetometer_alignment_skipped);
    }
    if (run.accelerometer)
        quality["accelerometer"] = accelerometerQualityJson(run.accelerometer->quality);
    if (run.gyroscope) {
        quality["gyroscope"] = gyroQualityJson(*run.gyroscope, dt_s);
        quality["gyroscope"]["scale_misalignment"] =
            run.gyroscope_scale ? gyroScaleQualityJson(run.gyroscope_scale->quality)
                                : Json("not fitted: " + run.gyroscope_scale_skipped);
        if (const auto& shift = run.thermal_gyro_shift_radps)
            quality["gyroscope"]["thermal_curve_moved"] = {
                {"shift_dps",
                 {shift->x() * kDegPerRad, shift->y() * kDegPerRad, shift->z() * kDegPerRad}},
                {"temperature_C", run.thermal_anchor_C}};
        else if (run.thermal_gyro_not_anchored)
            quality["gyroscope"]["thermal_curve_moved"] =
                "no: the still samples have no temperature";
    }
    return quality;
}

void printCalibrationRun(const calib::CalibrationRun& run) {
    if (run.magnetometer) {
        printMagnetometer(*run.magnetometer);
        if (run.magnetometer_alignment) {
            const calib::MagnetometerAlignmentFit& a = *run.magnetometer_alignment;
            std::printf(
                "  alignment to the accelerometer %.3f %.3f %.3f deg (+- %.3f %.3f %.3f), "
                "dip %.2f deg, dip residual %.3f deg (%.3f unaligned)\n",
                a.alignment_rad.x() * kDegPerRad, a.alignment_rad.y() * kDegPerRad,
                a.alignment_rad.z() * kDegPerRad, a.alignment_sigma_rad.x() * kDegPerRad,
                a.alignment_sigma_rad.y() * kDegPerRad, a.alignment_sigma_rad.z() * kDegPerRad,
                a.quality.dip_deg, a.quality.residual_rms_deg,
                a.quality.residual_unaligned_rms_deg);
        } else {
            std::printf("  alignment to the accelerometer not fitted: %s\n",
                        run.magnetometer_alignment_skipped.c_str());
        }
    }
    if (run.accelerometer) printAccelerometer(*run.accelerometer);
    if (run.gyroscope) printGyro(run);
}

}  // namespace imuwb::cli
