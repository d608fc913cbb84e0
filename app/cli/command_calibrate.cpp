// SPDX-License-Identifier: GPL-3.0-or-later
#include <cstdio>
#include <filesystem>

#include "cli_support.h"
#include "commands.h"
#include "imuwb/calib/magnetometer_fit.h"
#include "imuwb/io/calibration_json.h"
#include "imuwb/io/session_loader.h"

namespace imuwb::cli {

namespace {

using Json = nlohmann::ordered_json;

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

}  // namespace

// Fits the calibration of the sensors named and writes the profile (calibration_json.h).
int runCalibrate(const ArgList& argv) {
    const Args args(argv, {"o", "output", "board"}, {"json"});
    if (args.positional().size() != 2) throw UsageError("expected the sensor (mag) and one INPUT");
    const std::string& sensor = args.positional()[0];
    const std::string& input = args.positional()[1];
    if (sensor != "mag")
        throw UsageError("'" + sensor + "': only 'mag' can be calibrated in this version");
    const auto out = args.value("o") ? args.value("o") : args.value("output");
    if (!out) throw UsageError("missing -o PROFILE.json");

    const Session session = io::loadSession(input);
    std::vector<Vec3> mag;
    mag.reserve(session.samples.size());
    for (const ImuSample& s : session.samples) mag.push_back(s.mag_uT);
    const calib::MagnetometerFit fit = calib::fitMagnetometer(mag);

    calib::CalibrationProfile profile;
    profile.board =
        args.value("board", session.findMetadata("board") ? *session.findMetadata("board") : "");
    profile.created_utc = io::utcNowIso8601();
    profile.source = {std::filesystem::absolute(input).string(), session.samples.size(),
                      session.samples.front().t_s, session.samples.back().t_s};
    profile.magnetometer = fit.calibration;
    const std::string invalid = calib::validationError(profile);
    if (!invalid.empty())
        throw std::runtime_error("the fit produced an invalid profile: " + invalid);
    Json j = io::calibrationToJson(profile);
    j["quality"] = {{"magnetometer", magnetometerQualityJson(fit.quality)}};
    io::writeCalibrationJson(j, *out);

    const calib::MagnetometerCalibration& c = fit.calibration;
    const calib::MagnetometerQuality& q = fit.quality;
    if (args.flag("json")) {
        Json r{{"profile", *out},
               {"hard_iron_uT", {c.hard_iron_uT.x(), c.hard_iron_uT.y(), c.hard_iron_uT.z()}},
               {"hard_iron_sigma_uT",
                {c.hard_iron_sigma_uT.x(), c.hard_iron_sigma_uT.y(), c.hard_iron_sigma_uT.z()}},
               {"field_norm_uT", c.field_norm_uT},
               {"quality", magnetometerQualityJson(q)}};
        std::printf("%s\n", r.dump().c_str());
    } else {
        std::printf("magnetometer: %zu samples, %zu used after thinning, %zu held out (loss %s)\n",
                    q.samples_in, q.samples_used, q.samples_held_out, q.loss.c_str());
        for (int i = 0; i < 3; ++i)
            std::printf("  hard iron %c   %9.3f +- %.3f uT\n", "xyz"[i], c.hard_iron_uT(i),
                        c.hard_iron_sigma_uT(i));
        for (int r = 0; r < 3; ++r)
            std::printf("  soft iron     %8.5f %8.5f %8.5f   (+- %.5f %.5f %.5f)\n",
                        c.soft_iron(r, 0), c.soft_iron(r, 1), c.soft_iron(r, 2),
                        c.soft_iron_sigma(r, 0), c.soft_iron_sigma(r, 1), c.soft_iron_sigma(r, 2));
        std::printf("  field         %9.3f +- %.3f uT\n", c.field_norm_uT, c.field_norm_sigma_uT);
        std::printf(
            "  residual %.2f %% of the field (hold-out %.2f %%), coverage %.0f %%, condition "
            "%.3g\n",
            q.residual_rms_pct, q.holdout_rms_pct, q.coverage_percent, q.condition_number);
        std::printf("  MotionCal: gaps %.2f, variance %.2f %%, wobble %.2f %%, fit error %.2f %%\n",
                    q.motioncal_gaps, q.motioncal_variance_pct, q.motioncal_wobble_pct,
                    q.motioncal_fit_error_pct);
        for (const auto& g : q.gaps) std::printf("  hint: %s\n", g.c_str());
        std::printf("  %s\nwrote %s\n", q.verdict.c_str(), out->c_str());
    }
    return q.passed ? 0 : 3;
}

}  // namespace imuwb::cli
