// SPDX-License-Identifier: GPL-3.0-or-later
#include <cstdio>
#include <filesystem>

#include "calibration_report.h"
#include "cli_support.h"
#include "commands.h"
#include "imuwb/calib/thermal_fit.h"
#include "imuwb/flightlog/flight_log_session.h"
#include "imuwb/io/atomic_file.h"
#include "imuwb/io/calibration_json.h"
#include "imuwb/io/session_loader.h"

namespace imuwb::cli {

namespace {

// The profile a fit goes into: `--calibration BASE`'s, else the profile already at -o, which is
// then updated (a new user's walk: `calibrate accel -o board.json` after `calibrate mag -o
// board.json` replaced the profile, and its magnetometer section was gone without a word), else
// none. A file at -o that is not a profile is not written over.
struct BaseProfile {
    calib::CalibrationProfile profile;
    std::optional<std::string> path;  // where it was read; none: a new profile
    bool at_output = false;           // the profile at -o, updated
    nlohmann::json quality;           // its "quality" section as written (null: none)
    // The "quality" section of a profile at -o, whichever the base (the failed-gate rule).
    std::optional<nlohmann::json> output_quality;
};

// One profile file, read and parsed once: the profile, and what parseCalibrationJson does not
// keep (its quality, whether it is a simulator's truth).
BaseProfile readProfileFile(const std::string& path, bool at_output, bool* simulated = nullptr) {
    const std::string text = io::readWholeFile(path);
    BaseProfile p{io::parseCalibrationJson(text, path), path, at_output, {}, {}};
    const nlohmann::json j = nlohmann::json::parse(text, nullptr, false);
    if (j.is_object() && j.contains("quality")) p.quality = j["quality"];
    if (simulated) *simulated = j.is_object() && j.contains("simulation");
    return p;
}

BaseProfile readBase(const Args& args, const std::string& out) {
    BaseProfile at_out;
    std::error_code ec;
    if (std::filesystem::is_regular_file(out, ec)) {
        bool simulated = false;
        try {
            at_out = readProfileFile(out, true, &simulated);
        } catch (const std::exception& e) {
            throw std::runtime_error(out + ": not a calibration profile, so not written over (" +
                                     e.what() + "); give another -o");
        }
        if (simulated)
            throw std::runtime_error(out +
                                     ": a simulator's truth (it has a \"simulation\" section), "
                                     "not a fitted profile, so not written over; give another -o");
        at_out.output_quality = at_out.quality;
    }
    if (const auto path = args.value("calibration")) {
        std::error_code same_ec;
        BaseProfile named =
            readProfileFile(*path, std::filesystem::equivalent(*path, out, same_ec));
        named.output_quality = at_out.output_quality;
        if (at_out.path && !named.at_output)
            std::fprintf(stderr,
                         "calibrate: %s is replaced: its sections are not kept, --calibration %s "
                         "is the base\n",
                         out.c_str(), path->c_str());
        return named;
    }
    return at_out;
}

// The board the new profile is for: --board, else an updated profile's own, else the
// session's. A session's `board` is often only the port it was recorded on ("serial
// /dev/ttyACM0", which a replug renumbers), so a different one there is said, not refused; a
// --board that names another board than the profile at -o is refused (its sections would be
// mixed).
std::string boardOfProfile(const Args& args, const Session& session, const BaseProfile& base,
                           const std::string& input, const std::string& out) {
    const std::string* in_session = session.findMetadata("board");
    const bool updating = base.at_output && !base.profile.board.empty();
    if (const auto named = args.value("board")) {
        if (updating && *named != base.profile.board)
            throw std::runtime_error(out + " is the profile of board '" + base.profile.board +
                                     "', not '" + *named +
                                     "': give another -o to keep the two boards apart");
        return *named;
    }
    if (updating) {
        if (in_session && *in_session != base.profile.board)
            std::fprintf(stderr,
                         "calibrate: %s says board '%s'; %s is board '%s''s profile, updated as "
                         "that board's (give another -o if this is another board)\n",
                         input.c_str(), in_session->c_str(), out.c_str(),
                         base.profile.board.c_str());
        return base.profile.board;
    }
    return in_session ? *in_session : base.profile.board;
}

// A profile's sections hold in the rotation they were fitted under: a new fit under another
// one is not added to them (a review: a gyro fitted under px4:8 beside an accelerometer fitted
// under none, the profile then saying px4:8).
void refuseMixedRotations(const BaseProfile& base, const calib::BoardRotation& rotation) {
    const calib::CalibrationProfile& p = base.profile;
    const bool has_sections = p.magnetometer || p.accelerometer || p.gyroscope || p.thermal;
    const auto name = [](const calib::BoardRotation& r) {
        return r.isIdentity() ? std::string("none") : r.spec;
    };
    if (base.path && has_sections &&
        !rotation.sensor_to_body.isApprox(p.board_rotation.sensor_to_body, 1e-9))
        throw UsageError("the board rotation '" + name(rotation) + "' is not the one " +
                         *base.path + "'s sections were fitted under ('" + name(p.board_rotation) +
                         "'): give another -o, or calibrate every section under one rotation");
}

// The sections of a profile, by their names in the file's "quality".
struct Sections {
    bool magnetometer = false, accelerometer = false, gyroscope = false, gyroscope_noise = false,
         thermal = false;
};

Sections sectionsOf(const calib::CalibrationProfile& p) {
    return {p.magnetometer.has_value(), p.accelerometer.has_value(), p.gyroscope.has_value(),
            p.gyroscope_noise.has_value(), p.thermal.has_value()};
}

// Writes where this run's sections came from into each one's quality (the profile's `source` is
// the latest fit's; an updated profile's other sections came from elsewhere), keeps the base's
// quality for the rest, and returns the names of the base's sections left as they were.
std::vector<std::string> recordSections(nlohmann::ordered_json& j, const Sections& fitted,
                                        const BaseProfile& base) {
    const Sections in_base = sectionsOf(base.profile);
    std::vector<std::string> kept;
    const auto section = [&](bool was, bool now, const char* name, const char* said) {
        if (now && j["quality"].contains(name)) j["quality"][name]["source"] = j["source"];
        if (was && !now) kept.push_back(said);
    };
    section(in_base.magnetometer, fitted.magnetometer, "magnetometer", "magnetometer");
    section(in_base.accelerometer, fitted.accelerometer, "accelerometer", "accelerometer");
    section(in_base.gyroscope, fitted.gyroscope, "gyroscope", "gyroscope");
    section(in_base.gyroscope_noise, fitted.gyroscope_noise, "gyroscope_noise", "gyro noise model");
    section(in_base.thermal, fitted.thermal, "thermal", "thermal");
    if (base.quality.is_object())  // a failed gate must not vanish because the gyro was refitted
        for (const auto& [name, value] : base.quality.items())
            if (!j["quality"].contains(name)) j["quality"][name] = value;
    return kept;
}

void stamp(calib::CalibrationProfile& profile, const std::string& board,
           const calib::BoardRotation& rotation, const std::string& input, const Session& session) {
    profile.board = board;
    profile.board_rotation = rotation;
    profile.created_utc = io::utcNowIso8601();
    profile.source = {std::filesystem::absolute(input).string(), session.samples.size(),
                      session.samples.front().t_s, session.samples.back().t_s};
}

void printKept(const std::vector<std::string>& kept, const BaseProfile& base) {
    if (!kept.empty())
        std::printf("kept from %s: %s\n", base.path->c_str(), commaSeparated(kept).c_str());
}

// A PX4 or ArduPilot log carries the board's own calibration, every parameter with its type
// (read again from the file: the session keeps only what corrected its readings).
std::vector<flightlog::StoredParameter> storedCalibration(const std::string& input) {
    if (const std::string ext = io::lowerExtension(input); ext == ".ulg")
        return flightlog::calibrationParameters(flightlog::readUlog(input));
    else if (ext == ".bin")
        return flightlog::calibrationParameters(flightlog::readDataflash(input));
    return {};
}

// A log's readings were corrected by the board's stored calibration, which the session says
// (flightlog::loggedCorrections): a fit to them is a residual (a check of the board's
// calibration), which export must not write as the board's own. The sections kept from the
// base keep their verdict; those fitted now (`fitted`: whether, and the section) get this
// run's. The thermal curves correct the gyro's bias and the accelerometer's: by both sensors'.
// `thermal_moved`: the kept thermal gyro curve was moved to this run's gyro bias
// (calibration_run.h), so the gyro's verdict is added to the thermal section's.
void markLogResiduals(nlohmann::ordered_json& j, const std::string& input, const Session& session,
                      const std::vector<std::pair<bool, const char*>>& fitted,
                      bool thermal_moved = false) {
    // The base's verdicts as logCorrectedSections reads them (an entry not a list of strings
    // is none).
    io::LogCorrectedSections corrected = io::logCorrectedSections(j["quality"]);
    for (const auto& [fitted_here, section] : fitted) {
        if (!fitted_here) continue;
        corrected.erase(section);
        std::vector<std::string> by = flightlog::sectionCorrections(session, section);
        if (by.empty()) continue;
        std::fprintf(stderr,
                     "warning: %s: its %s readings were logged corrected by the board's stored "
                     "calibration (%s): this fit is what is left on top of it, a check of that "
                     "calibration, not the board's own; export refuses it\n",
                     input.c_str(),
                     std::string(section) == "thermal" ? "gyroscope and accelerometer" : section,
                     commaSeparated(by).c_str());
        corrected[section] = std::move(by);
    }
    if (thermal_moved && corrected.count("gyroscope")) {
        flightlog::mergeCorrections(corrected["thermal"], corrected.at("gyroscope"));
        std::fprintf(stderr,
                     "warning: %s: the kept thermal gyro curve was moved to this residual bias: "
                     "export refuses the thermal section too\n",
                     input.c_str());
    }
    if (corrected.empty())
        j["quality"].erase(io::kLogCorrectedKey);
    else
        j["quality"][io::kLogCorrectedKey] = corrected;
}

// `calibrate thermal`: a still board warming through 10 K or more (thermal_fit.h); the base
// profile's sections are kept and the thermal section is added.
int calibrateThermal(const Args& args, const std::string& input, const std::string& out,
                     const Session& session, const BaseProfile& base, const std::string& board,
                     const calib::BoardRotation& rotation) {
    const calib::ThermalFit fit = calib::fitThermal(session.samples);
    calib::CalibrationProfile profile = base.profile;
    profile.thermal = fit.calibration;
    stamp(profile, board, rotation, input, session);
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
    Sections fitted;
    fitted.thermal = true;
    const std::vector<std::string> kept = recordSections(j, fitted, base);
    markLogResiduals(j, input, session, {{true, "thermal"}});
    io::writeCalibrationJson(j, out);
    if (args.flag("json")) {
        std::printf(
            "%s\n",
            nlohmann::ordered_json{{"profile", out}, {"kept", kept}, {"quality", j["quality"]}}
                .dump()
                .c_str());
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
    printKept(kept, base);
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
    // --calibration may name -o as well: that is the update a profile at -o gets anyway.
    const auto out = args.output({input});
    if (!out) throw UsageError("missing -o PROFILE.json");

    const BaseProfile base = readBase(args, *out);
    Session session = loadInput(input);
    const calib::BoardRotation rotation =
        applyBoardRotation(args, session, base.profile.board_rotation);
    refuseMixedRotations(base, rotation);
    const std::string board = boardOfProfile(args, session, base, input, *out);
    if (sensor == "thermal")
        return calibrateThermal(args, input, *out, session, base, board, rotation);
    calib::CalibrationRequest request;
    request.magnetometer = sensor == "mag" || sensor == "all";
    request.accelerometer = sensor == "accel" || sensor == "all";
    request.gyroscope = sensor == "gyro" || sensor == "all";
    calib::CalibrationRun run = calib::runCalibration(session.samples, request, base.profile);

    calib::CalibrationProfile& profile = run.profile;
    stamp(profile, board, rotation, input, session);
    const std::string invalid = calib::validationError(profile);
    if (!invalid.empty())
        throw std::runtime_error("the fit produced an invalid profile: " + invalid);
    const double dt = (session.samples.back().t_s - session.samples.front().t_s) /
                      static_cast<double>(std::max<std::size_t>(1, session.samples.size() - 1));
    nlohmann::ordered_json j = io::calibrationToJson(profile);
    j["quality"] = calibrationQualityJson(run, dt);
    const Sections fitted{request.magnetometer, request.accelerometer, request.gyroscope,
                          run.gyroscope && run.gyroscope->noiseCalibration().has_value(), false};
    const std::vector<std::string> kept = recordSections(j, fitted, base);
    // A PX4 or ArduPilot log carries the board's own calibration: kept next to the
    // workbench's fit.
    const std::vector<flightlog::StoredParameter> stored = storedCalibration(input);
    if (!stored.empty()) {
        nlohmann::ordered_json stored_json = nlohmann::ordered_json::object();
        // Each in the log's own type: an int32 device id as 1310988, not 1310988.0; a float
        // scale of 1 as 1.0, not as an integer.
        for (const auto& p : stored) {
            if (p.integer)
                stored_json[p.name] = static_cast<std::int64_t>(p.value);
            else
                stored_json[p.name] = p.value;
        }
        j["quality"]["board_stored_calibration"] = stored_json;
    }
    markLogResiduals(j, input, session,
                     {{request.magnetometer, "magnetometer"},
                      {request.accelerometer, "accelerometer"},
                      {request.gyroscope, "gyroscope"}},
                     run.thermal_gyro_shift_radps.has_value());
    // A fit that failed its gate is written to be looked at, but never over a profile there:
    // a board's calibration that passed was replaced by one that did not (exit 3 said it, the
    // file was gone).
    // (A file there that records a failed gate itself is the one exception: a failed fit may
    // replace a failed fit.)
    const bool left_as_it_was = !run.passed && base.output_quality &&
                                io::failedGates(io::qualityGates(*base.output_quality)).empty();
    if (left_as_it_was)
        std::fprintf(stderr,
                     "calibrate: the fit failed its quality gate: %s left as it was (give a new "
                     "-o to keep the failed fit)\n",
                     out->c_str());
    else
        io::writeCalibrationJson(j, *out);

    if (args.flag("json")) {
        nlohmann::ordered_json r{
            {"profile", *out},
            {"written", !left_as_it_was},
            {"passed", run.passed},
            {"kept", kept},
            {"fitted_to_replaced_accelerometer", run.fitted_to_replaced_accelerometer},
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
                "the board's own stored calibration (the log's sensor readings are already "
                "corrected by it):\n");
            for (const auto& p : stored)
                std::printf("  %-20s %s\n", p.name.c_str(),
                            parameterText(p.value, p.integer).c_str());
        }
        if (!left_as_it_was) {
            printKept(kept, base);
            std::printf("wrote %s\n", out->c_str());
        }
    }
    for (const std::string& what : run.fitted_to_replaced_accelerometer)
        std::fprintf(stderr,
                     "calibrate: the %s, kept from %s, was fitted against the accelerometer "
                     "calibration this run replaced: calibrate %s again to fit it to the new "
                     "one\n",
                     what.c_str(), base.path ? base.path->c_str() : "the base",
                     what.rfind("magnetometer", 0) == 0 ? "mag" : "gyro");
    if (run.thermal_gyro_not_anchored && !left_as_it_was)
        std::fprintf(stderr,
                     "calibrate: %s keeps a thermal gyro curve, which sets the bias of every "
                     "sample with a temperature; this session's still samples have none, so the "
                     "curve was not moved to the bias fitted here (record with the temperature, "
                     "or run calibrate thermal again)\n",
                     out->c_str());
    // This run passed, but a section kept from the base records a failed gate: the profile
    // written still fails it (exports refuse it), which exit 0 alone did not tell (a review).
    if (run.passed && !left_as_it_was && !kept.empty())
        if (const std::string failed = io::failedGates(io::qualityGates(j["quality"]));
            !failed.empty())
            std::fprintf(stderr,
                         "calibrate: %s still records a failed quality gate, kept from its "
                         "base: %s\n",
                         out->c_str(), failed.c_str());
    return run.passed ? 0 : 3;
}

}  // namespace imuwb::cli
