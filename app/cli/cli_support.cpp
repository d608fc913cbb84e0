// SPDX-License-Identifier: GPL-3.0-or-later
#include "cli_support.h"

#include <cmath>
#include <sstream>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "imuwb/calib/ekf_gyro_noise.h"
#include "imuwb/ekf_parameters.h"
#include "imuwb/filter_factory.h"
#include "imuwb/io/atomic_file.h"
#include "imuwb/io/calibration_json.h"
#include "imuwb/io/session_loader.h"

namespace imuwb::cli {

Args::Args(const std::vector<std::string>& argv, const std::set<std::string>& value_options,
           const std::set<std::string>& flag_options) {
    for (std::size_t i = 0; i < argv.size(); ++i) {
        const std::string& a = argv[i];
        const bool short_option = a.size() == 2 && a[0] == '-' && std::isalpha(a[1]);
        if (!short_option && (a.size() < 3 || a.rfind("--", 0) != 0)) {
            positional_.push_back(a);
            continue;
        }
        std::string name = a.substr(short_option ? 1 : 2), val;
        const std::size_t eq = name.find('=');
        const bool inline_value = eq != std::string::npos;
        if (inline_value) {
            val = name.substr(eq + 1);
            name = name.substr(0, eq);
        }
        if (flag_options.count(name)) {
            if (inline_value) throw UsageError("option --" + name + " takes no value");
            flags_.insert(name);
        } else if (value_options.count(name)) {
            if (!inline_value) {
                if (i + 1 >= argv.size()) throw UsageError("option --" + name + " needs a value");
                val = argv[++i];
            }
            values_[name] = val;
            all_values_[name].push_back(val);
        } else {
            throw UsageError("unknown option --" + name);
        }
    }
}

std::optional<std::string> Args::value(const std::string& name) const {
    const auto it = values_.find(name);
    if (it == values_.end()) return std::nullopt;
    return it->second;
}

std::string Args::value(const std::string& name, const std::string& fallback) const {
    return value(name).value_or(fallback);
}

std::vector<std::string> Args::values(const std::string& name) const {
    const auto it = all_values_.find(name);
    return it == all_values_.end() ? std::vector<std::string>{} : it->second;
}

namespace {
// The whole of `text` as a T (std::from_chars), or nothing.
template <class T>
std::optional<T> parseWhole(const std::string& text) {
    T x{};
    const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), x);
    if (ec != std::errc() || ptr != text.data() + text.size()) return std::nullopt;
    return x;
}
}  // namespace

template <class T>
T Args::parsedValue(const std::string& name, T fallback, const char* what) const {
    const auto v = value(name);
    if (!v) return fallback;
    const auto x = parseWhole<T>(*v);
    if (!x) throw UsageError("--" + name + ": '" + *v + "' is not " + what);
    return *x;
}

double Args::number(const std::string& name, double fallback) const {
    const double x = parsedValue<double>(name, fallback, "a number");
    if (!std::isfinite(x)) throw UsageError("--" + name + ": must be a finite number");
    return x;
}

double Args::number(const std::string& name, double fallback, double min, double max) const {
    if (!value(name)) return fallback;  // the command's own default, whatever it means
    const double x = number(name, fallback);
    if (x < min || x > max) {
        std::ostringstream range;
        range << "--" << name << ": " << *value(name) << " is outside " << min << ".." << max;
        throw UsageError(range.str());
    }
    return x;
}

long Args::integer(const std::string& name, long fallback, long min, long max) const {
    if (!value(name)) return fallback;
    const long x = integer(name, fallback);
    if (x < min || x > max)
        throw UsageError("--" + name + ": " + *value(name) + " is outside " + std::to_string(min) +
                         ".." + std::to_string(max));
    return x;
}

long Args::integer(const std::string& name, long fallback) const {
    return parsedValue<long>(name, fallback, "an integer");
}

std::optional<std::string> Args::output(const std::vector<std::string>& inputs) const {
    const auto out = value("o") ? value("o") : value("output");
    // Outputs are written atomically (a temporary file renamed), which a pipe cannot be.
    if (out && (*out == "-" || out->empty()))
        throw UsageError("-o " + (out->empty() ? std::string("''") : *out) +
                         ": an output is a file (standard output is not one: every output is "
                         "written whole or not at all); give a file name");
    if (out) io::refuseOutputOverInput(*out, inputs);
    return out;
}

Session loadInput(const std::string& path) {
    Session session = io::loadSession(path);
    if (const std::string* damage = session.findMetadata("damage")) {
        if (io::isFlightLog(path))
            std::fprintf(stderr,
                         "%s: damaged: %s; what precedes and follows the damage is read "
                         "(imu-workbench-cli info lists every damaged place)\n",
                         path.c_str(), damage->c_str());
        else  // the file itself is whole: the log it was converted from was not
            std::fprintf(stderr, "%s: converted from a damaged flight log (%s)\n", path.c_str(),
                         damage->c_str());
    }
    return session;
}

const std::string& Args::onePositional(const char* what) const {
    if (positional_.size() != 1)
        throw UsageError(std::string("expected exactly one ") + what + ", got " +
                         std::to_string(positional_.size()));
    return positional_.front();
}

std::unique_ptr<AttitudeFilter> makeConfiguredFilter(
    const std::string& name, const std::optional<std::string>& sets,
    const std::optional<calib::GyroNoiseCalibration>& gyro_noise) {
    try {
        if (!sets && !gyro_noise) return makeFilter(name);
        if (!isEkfFilter(name)) {
            if (sets) throw UsageError("--set applies to the EKF filters only");
            return makeFilter(name);  // the gyro integrator has no noise model to take
        }
        AttitudeEkfConfig config = defaultEkfConfig(name);
        if (gyro_noise) calib::applyGyroNoiseModel(*gyro_noise, config);
        std::size_t start = 0;
        while (sets && start <= sets->size()) {
            const std::size_t comma = std::min(sets->find(',', start), sets->size());
            setEkfParameter(config, sets->substr(start, comma - start));
            start = comma + 1;
        }
        return makeFilter(config);
    } catch (const std::invalid_argument& e) {
        throw UsageError(e.what());
    }
}

calib::BoardRotation applyBoardRotation(const Args& args, Session& session,
                                        const calib::BoardRotation& profile_rotation) {
    calib::BoardRotation rotation = profile_rotation;
    if (const auto spec = args.value("board-rotation")) {
        try {
            rotation = calib::parseBoardRotation(*spec);
        } catch (const std::invalid_argument& e) {
            throw UsageError(std::string("--board-rotation: ") + e.what());
        }
        if (!profile_rotation.isIdentity() &&
            !rotation.sensor_to_body.isApprox(profile_rotation.sensor_to_body, 1e-9))
            throw UsageError("--board-rotation " + *spec + " contradicts the profile's '" +
                             profile_rotation.spec + "' (its sections were fitted under it)");
    }
    if (const auto applied = session.findMetadata("board_rotation")) {
        const calib::BoardRotation recorded = calib::parseBoardRotation(*applied);
        if (!rotation.isIdentity() &&
            !rotation.sensor_to_body.isApprox(recorded.sensor_to_body, 1e-9))
            throw UsageError("the session was recorded with the board rotation '" + *applied +
                             "' already applied, not '" + rotation.spec + "'");
        return recorded;
    }
    if (rotation.isIdentity()) return rotation;
    for (ImuSample& s : session.samples) s = rotation.apply(s);
    session.setMetadata("board_rotation", rotation.spec);
    return rotation;
}

CalibrationOption applyCalibrationOption(const Args& args, Session& session) {
    const auto path = args.value("calibration");
    const bool noise = args.flag("gyro-noise-from-profile");
    if (!path) {
        if (noise) throw UsageError("--gyro-noise-from-profile needs --calibration PROFILE.json");
        applyBoardRotation(args, session, {});
        return {};
    }
    const calib::CalibrationProfile profile = io::readCalibrationProfile(*path);
    // Applied all the same (to look at a failed fit is why it was written), but not unsaid: the
    // figures that follow are with a calibration that did not pass.
    if (const std::string failed = io::failedGates(io::readQualityGates(*path)); !failed.empty())
        std::fprintf(stderr,
                     "warning: %s failed its quality gate: %s (applied all the same; the figures "
                     "are with it)\n",
                     path->c_str(), failed.c_str());
    const calib::BoardRotation rotation = applyBoardRotation(args, session, profile.board_rotation);
    const calib::Corrector correct(profile);
    for (ImuSample& s : session.samples) s = correct(s);
    std::string parts;
    if (profile.magnetometer) parts += " magnetometer";
    if (profile.accelerometer) parts += " accelerometer";
    if (profile.gyroscope) parts += " gyroscope";
    if (profile.thermal) parts += " thermal";
    CalibrationOption out;
    out.report = "calibrated with " + *path + ":" + parts;
    if (!rotation.isIdentity())
        out.report += "; board rotation " + rotation.spec + " (" + rotation.description + ")";
    if (noise) {
        if (!profile.gyroscope_noise)
            throw UsageError(*path +
                             ": no gyroscope_noise section for --gyro-noise-from-profile (fit "
                             "it from a still recording of 600 s or more)");
        out.gyro_noise = profile.gyroscope_noise;
        out.report += "; the EKF's gyro noise from its noise model";
    }
    return out;
}

namespace {
std::string printf(const char* fmt, auto... args) {
    char buf[512];
    std::snprintf(buf, sizeof buf, fmt, args...);
    return buf;
}
}  // namespace

std::string formatEvaluation(const EvaluationResult& r) {
    std::string s;
    s += printf("filter               %s\n", r.filter.c_str());
    s += printf("scored against       the %s, %.3f-%.3f s%s\n", r.reference.c_str(),
                r.scored_from_s, r.scored_to_s,
                r.heading_aligned ? " (heading from the reference's at the start)" : "");
    s += printf("total RMSE           %8.3f deg\n", r.total_rmse_deg);
    s += printf("heading RMSE         %8.3f deg\n", r.heading_rmse_deg);
    s += printf("inclination RMSE     %8.3f deg\n", r.inclination_rmse_deg);
    s += printf("inclination p99/max  %8.3f / %.3f deg\n", r.inclination_p99_deg,
                r.inclination_max_deg);
    s += printf("roll/pitch/yaw RMSE  %8.3f / %.3f / %.3f deg\n", r.roll_rmse_deg, r.pitch_rmse_deg,
                r.yaw_rmse_deg);
    s += printf("samples              %zu (scored %zu, rejected %zu)\n", r.samples, r.scored,
                r.rejected);
    if (r.mag_delay_s)
        s += printf(
            "magnetometer delay   %8.2f ms behind the gyro (turned back by it; %zu held "
            "readings)\n",
            1e3 * *r.mag_delay_s, r.rejections.held_mag);
    if (const auto& k = r.gyro_scale_correction)
        s += printf(
            "gyro scale           %+.2f / %+.2f / %+.2f %% (x/y/z; the true rate is the "
            "reading times 1 + this)\n",
            1e2 * k->x(), 1e2 * k->y(), 1e2 * k->z());
    s += printf("throughput           %.0f samples/s\n", r.samples_per_second);
    return s;
}

std::string evaluationJson(const EvaluationResult& r, const char* magnetometer) {
    nlohmann::ordered_json j;
    j["filter"] = r.filter;
    j["reference"] = r.reference;
    if (magnetometer) j["magnetometer"] = magnetometer;
    j["scored_from_s"] = r.scored_from_s;
    j["scored_to_s"] = r.scored_to_s;
    j["heading_aligned"] = r.heading_aligned;
    j["reference_offset_s"] = r.reference_offset_s;
    j["total_rmse_deg"] = r.total_rmse_deg;
    j["heading_rmse_deg"] = r.heading_rmse_deg;
    j["inclination_rmse_deg"] = r.inclination_rmse_deg;
    j["inclination_p99_deg"] = r.inclination_p99_deg;
    j["inclination_max_deg"] = r.inclination_max_deg;
    j["roll_rmse_deg"] = r.roll_rmse_deg;
    j["pitch_rmse_deg"] = r.pitch_rmse_deg;
    j["yaw_rmse_deg"] = r.yaw_rmse_deg;
    j["samples"] = r.samples;
    j["scored"] = r.scored;
    j["rejected"] = r.rejected;
    const RejectionCounts& c = r.rejections;
    j["rejections"] = {{"non_finite", c.non_finite},
                       {"implausible", c.implausible},
                       {"bad_time_step", c.bad_time_step},
                       {"zero_acc", c.zero_acc},
                       {"zero_mag", c.zero_mag},
                       {"held_mag", c.held_mag},
                       {"saturated_gyro", c.saturated_gyro},
                       {"saturated_acc", c.saturated_acc},
                       {"mag_disturbed", c.mag_disturbed},
                       {"numeric_faults", c.numeric_faults}};
    j["samples_per_second"] = r.samples_per_second;
    if (r.mag_delay_s)
        j["mag_delay_s"] = *r.mag_delay_s;
    else
        j["mag_delay_s"] = nullptr;
    if (const auto& k = r.gyro_scale_correction)
        j["gyro_scale_correction"] = {k->x(), k->y(), k->z()};
    else
        j["gyro_scale_correction"] = nullptr;
    return j.dump();
}

std::string formatComparisonTable(const std::vector<EvaluationResult>& results) {
    std::string s = printf("%-12s %9s %9s %9s %9s %9s\n", "filter", "total", "heading", "incl",
                           "incl_p99", "incl_max");
    for (const auto& r : results)
        s += printf("%-12s %9.3f %9.3f %9.3f %9.3f %9.3f\n", r.filter.c_str(), r.total_rmse_deg,
                    r.heading_rmse_deg, r.inclination_rmse_deg, r.inclination_p99_deg,
                    r.inclination_max_deg);
    return s;
}

std::string refuseFailedProfile(const Args& args, const std::string& profile_path,
                                const std::vector<std::string>& sections) {
    std::vector<io::QualityGate> gates = io::readQualityGates(profile_path);
    if (!sections.empty())
        std::erase_if(gates, [&](const io::QualityGate& g) {
            return std::find(sections.begin(), sections.end(), g.section) == sections.end();
        });
    const std::string failed = io::failedGates(gates);
    if (failed.empty()) return failed;
    if (!args.flag("accept-failed"))
        throw std::runtime_error(profile_path + " failed its quality gate: " + failed +
                                 "; calibrate again, or give --accept-failed to take it as it is");
    std::fprintf(stderr, "warning: %s failed its quality gate: %s (taken: --accept-failed)\n",
                 profile_path.c_str(), failed.c_str());
    return failed;
}

void refuseLogResidual(const std::string& input, const calib::CalibrationProfile& profile,
                       bool magnetometer_only) {
    const std::string why = io::logResidualRefusal(
        io::logCorrectedSections(io::readQualitySection(input)), profile, magnetometer_only);
    if (!why.empty()) throw std::runtime_error(input + ": " + why);
}

std::string commaSeparated(const std::vector<std::string>& names) {
    std::string text;
    for (const std::string& n : names) text += (text.empty() ? "" : ", ") + n;
    return text;
}

std::string parameterText(double value, bool integer) {
    char text[64];
    std::snprintf(text, sizeof text, integer ? "%.0f" : "%.6g", value);
    std::string s = text;
    if (!integer && std::isfinite(value) && s.find_first_of(".e") == std::string::npos) s += ".0";
    return s;
}

}  // namespace imuwb::cli
