// SPDX-License-Identifier: GPL-3.0-or-later
#include <cstdio>
#include <filesystem>

#include "calibration_report.h"
#include "cli_support.h"
#include "commands.h"
#include "imuwb/calib/thermal_fit.h"
#include "imuwb/flightlog/flight_log_session.h"
#include "imuwb/io/calibration_json.h"
#include "imuwb/io/session_loader.h"

namespace imuwb::cli {

namespace {

// `calibrate thermal`: a still board warming through 10 K or more (thermal_fit.h); the base
// profile's sections are kept and the thermal section is added.
int calibrateThermal(const Args& args, const std::string& input, const std::string& out,
                     const Session& session, calib::CalibrationProfile profile,
                     const calib::BoardRotation& rotation) {
    const calib::ThermalFit fit = calib::fitThermal(session.samples);
    profile.thermal = fit.calibration;
    profile.board_rotation = rotation;
    profile.board = args.value(
        "board", session.findMetadata("board") ? *session.findMetadata("board") : profile.board);
    profile.created_utc = io::utcNowIso8601();
    profile.source = {std::filesystem::absolute(input).string(), session.samples.size(),
                      session.samples.front().t_s, session.samples.back().t_s};
    nlohmann::ordered_json j = io::calibrationToJson(profile);
    const calib::ThermalQuality& q = fit.quality;
    nlohmann::ordered_json axes = nlohmann::ordered_json::array();
    for (int i = 0; i < 3; ++i)
        axes.push_back(
            {{"gyro_order", fit.calibration.gyro_radps[i].order},
             {"gyro_residual_rms_dps", q.gyro[i].residual_rms / kRadPerDeg},
             {"gyro_aic_by_order", q.gyro[i].aic},
             {"accel_order", fit.calibration.accel_mps2[i].order},
             {"accel_residual_rms_mg", q.accel[i].residual_rms / kStandardGravity_mps2 * 1000.0},
             {"accel_aic_by_order", q.accel[i].aic}});
    j["quality"]["thermal"] = {{"samples_in", q.samples_in},
                               {"still_samples", q.still_samples},
                               {"bins", q.bins},
                               {"span_K", q.span_K},
                               {"model_choice", "AIC"},
                               {"axes", axes}};
    keepBaseQuality(args, j["quality"]);
    io::writeCalibrationJson(j, out);
    if (args.flag("json")) {
        std::printf(
            "%s\n",
            nlohmann::ordered_json{{"profile", out}, {"quality", j["quality"]}}.dump().c_str());
        return 0;
    }
    const calib::ThermalCalibration& c = fit.calibration;
    std::printf("thermal: %zu still samples in %zu bins, %.1f to %.1f deg C (reference %.1f)\n",
                q.still_samples, q.bins, c.min_C, c.max_C, c.reference_C);
    for (int i = 0; i < 3; ++i) {
        const calib::ThermalPolynomial& g = c.gyro_radps[i];
        const calib::ThermalPolynomial& a = c.accel_mps2[i];
        std::printf(
            "  %c: gyro order %d, bias %.4f deg/s at the reference, %.5f deg/s/K (residual "
            "%.4f deg/s); accel order %d, %.4f mg/K (residual %.3f mg)\n",
            "xyz"[i], g.order, g.coefficients(0) / kRadPerDeg, g.coefficients(1) / kRadPerDeg,
            q.gyro[i].residual_rms / kRadPerDeg, a.order,
            a.coefficients(1) / kStandardGravity_mps2 * 1000.0,
            q.accel[i].residual_rms / kStandardGravity_mps2 * 1000.0);
    }
    std::printf("wrote %s\n", out.c_str());
    return 0;
}

}  // namespace

// Fits the calibration of the sensors named and writes the profile (calibration_json.h).
int runCalibrate(const ArgList& argv) {
    const Args args(argv, {"o", "output", "board", "calibration", "board-rotation"}, {"json"});
    if (args.positional().size() != 2)
        throw UsageError("expected the sensor (mag, accel, gyro or all) and one INPUT");
    const std::string& sensor = args.positional()[0];
    const std::string& input = args.positional()[1];
    if (sensor != "mag" && sensor != "accel" && sensor != "gyro" && sensor != "all" &&
        sensor != "thermal")
        throw UsageError("'" + sensor + "': calibrate mag, accel, gyro, all or thermal");
    const auto out = args.output({input, args.value("calibration", "")});
    if (!out) throw UsageError("missing -o PROFILE.json");

    calib::CalibrationProfile base;
    if (const auto path = args.value("calibration")) base = io::readCalibrationProfile(*path);
    Session session = loadInput(input);
    const calib::BoardRotation rotation = applyBoardRotation(args, session, base.board_rotation);
    if (sensor == "thermal") return calibrateThermal(args, input, *out, session, base, rotation);
    calib::CalibrationRequest request;
    request.magnetometer = sensor == "mag" || sensor == "all";
    request.accelerometer = sensor == "accel" || sensor == "all";
    request.gyroscope = sensor == "gyro" || sensor == "all";
    calib::CalibrationRun run = calib::runCalibration(session.samples, request, base);

    calib::CalibrationProfile& profile = run.profile;
    profile.board_rotation = rotation;
    profile.board = args.value(
        "board", session.findMetadata("board") ? *session.findMetadata("board") : base.board);
    profile.created_utc = io::utcNowIso8601();
    profile.source = {std::filesystem::absolute(input).string(), session.samples.size(),
                      session.samples.front().t_s, session.samples.back().t_s};
    const std::string invalid = calib::validationError(profile);
    if (!invalid.empty())
        throw std::runtime_error("the fit produced an invalid profile: " + invalid);
    const double dt = (session.samples.back().t_s - session.samples.front().t_s) /
                      static_cast<double>(std::max<std::size_t>(1, session.samples.size() - 1));
    nlohmann::ordered_json j = io::calibrationToJson(profile);
    j["quality"] = calibrationQualityJson(run, dt);
    keepBaseQuality(args, j["quality"]);
    // A PX4 log carries the board's own calibration: kept next to the workbench's fit.
    std::vector<flightlog::StoredParameter> stored;
    if (std::filesystem::path(input).extension() == ".ulg")
        stored = flightlog::calibrationParameters(flightlog::readUlog(input));
    if (!stored.empty()) {
        nlohmann::ordered_json px4 = nlohmann::ordered_json::object();
        // Each in the log's own type: an int32 device id as 1310988, not 1310988.0; a float
        // scale of 1 as 1.0, not as an integer.
        for (const auto& p : stored) {
            if (p.integer)
                px4[p.name] = static_cast<std::int64_t>(p.value);
            else
                px4[p.name] = p.value;
        }
        j["quality"]["board_stored_calibration"] = px4;
    }
    // A fit that failed its gate is written to be looked at, but never over a profile there:
    // a board's calibration that passed was replaced by one that did not (exit 3 said it, the
    // file was gone).
    // (A file there that records a failed gate itself is the one exception: a failed fit may
    // replace a failed fit.)
    std::error_code exists_ec;
    const bool kept = !run.passed && std::filesystem::exists(*out, exists_ec) && [&] {
        try {
            return io::failedGates(io::readQualityGates(*out)).empty();
        } catch (const std::exception&) {
            return true;  // not a profile: not ours to replace with a failed fit
        }
    }();
    if (kept)
        std::fprintf(stderr,
                     "calibrate: the fit failed its quality gate: %s left as it was (give a new "
                     "-o to keep the failed fit)\n",
                     out->c_str());
    else
        io::writeCalibrationJson(j, *out);

    if (args.flag("json")) {
        nlohmann::ordered_json r{{"profile", *out},
                                 {"written", !kept},
                                 {"passed", run.passed},
                                 {"quality", j["quality"]}};
        if (run.magnetometer) {
            const Vec3& b = run.magnetometer->calibration.hard_iron_uT;
            const Vec3& bs = run.magnetometer->calibration.hard_iron_sigma_uT;
            r["hard_iron_uT"] = {b.x(), b.y(), b.z()};
            r["hard_iron_sigma_uT"] = {bs.x(), bs.y(), bs.z()};
            r["field_norm_uT"] = run.magnetometer->calibration.field_norm_uT;
        }
        std::printf("%s\n", r.dump().c_str());
    } else {
        printCalibrationRun(run);
        if (!stored.empty()) {
            std::printf(
                "the board's own stored calibration (PX4 parameters; the log's "
                "vehicle_magnetometer and sensor_combined are already corrected by it):\n");
            for (const auto& p : stored)
                std::printf("  %-20s %s\n", p.name.c_str(),
                            parameterText(p.value, p.integer).c_str());
        }
        if (!kept) std::printf("wrote %s\n", out->c_str());
    }
    return run.passed ? 0 : 3;
}

}  // namespace imuwb::cli
