// SPDX-License-Identifier: GPL-3.0-or-later
#include "imuwb/io/calibration_json.h"

#include "imuwb/flightlog/flight_log_session.h"

#include <QDateTime>
#include <cmath>

#include "imuwb/io/atomic_file.h"

namespace imuwb::io {

using Json = nlohmann::ordered_json;
using calib::CalibrationProfile;

namespace {

template <int N>
Json vec(const Eigen::Matrix<double, N, 1>& v) {
    Json a = Json::array();
    for (int i = 0; i < N; ++i) a.push_back(v(i));
    return a;
}
Json mat(const Eigen::Matrix3d& m) {
    Json rows = Json::array();
    for (int r = 0; r < 3; ++r) rows.push_back(vec<3>(m.row(r).transpose()));
    return rows;
}
template <class V>
Json param(const V& value, const V& sigma) {
    return Json{{"value", value}, {"sigma", sigma}};
}

// Reading with the path of the field in every message.
class Reader {
  public:
    explicit Reader(std::string name) : name_(std::move(name)) {}

    [[noreturn]] void fail(const std::string& field, const std::string& what) const {
        throw CalibrationFileError(name_ + ": " + field + ": " + what);
    }
    const Json& member(const Json& j, const std::string& key, const std::string& field) const {
        if (!j.is_object()) fail(field, "must be an object");
        const auto it = j.find(key);
        if (it == j.end()) fail(field.empty() ? key : field + "." + key, "is missing");
        return *it;
    }
    double number(const Json& j, const std::string& field) const {
        if (!j.is_number()) fail(field, "must be a number");
        const double v = j.get<double>();
        if (!std::isfinite(v)) fail(field, "must be finite");
        return v;
    }
    template <int N>
    Eigen::Matrix<double, N, 1> vector(const Json& j, const std::string& field) const {
        if (!j.is_array() || j.size() != N)
            fail(field, "must be an array of " + std::to_string(N) + " numbers");
        Eigen::Matrix<double, N, 1> v;
        for (int i = 0; i < N; ++i) v(i) = number(j[i], field + "[" + std::to_string(i) + "]");
        return v;
    }
    Vec3 vec3(const Json& j, const std::string& field) const { return vector<3>(j, field); }
    calib::Vec6 vec6(const Json& j, const std::string& field) const { return vector<6>(j, field); }
    Eigen::Matrix3d mat3(const Json& j, const std::string& field) const {
        if (!j.is_array() || j.size() != 3) fail(field, "must be a 3 x 3 array of numbers");
        Eigen::Matrix3d m;
        for (int r = 0; r < 3; ++r)
            m.row(r) = vec3(j[r], field + "[" + std::to_string(r) + "]").transpose();
        return m;
    }
    // {"value": v, "sigma": s} read with `get`.
    template <class T, class Get>
    void param(const Json& section, const std::string& key, const std::string& field, T& value,
               T& sigma, Get get) const {
        const std::string f = field + "." + key;
        const Json& p = member(section, key, field);
        value = (this->*get)(member(p, "value", f), f + ".value");
        sigma = (this->*get)(member(p, "sigma", f), f + ".sigma");
    }
    std::string text(const Json& j, const std::string& field) const {
        if (!j.is_string()) fail(field, "must be a string");
        return j.get<std::string>();
    }

  private:
    std::string name_;
};

}  // namespace

Json calibrationToJson(const CalibrationProfile& p) {
    Json j;
    j["schema"] = kCalibrationSchema;
    j["schema_version"] = CalibrationProfile::kSchemaVersion;
    j["board"] = p.board;
    j["created_utc"] = p.created_utc;
    j["source"] = {{"file", p.source.file},
                   {"samples", p.source.samples},
                   {"t_begin_s", p.source.t_begin_s},
                   {"t_end_s", p.source.t_end_s}};
    if (p.magnetometer) {
        const auto& m = *p.magnetometer;
        j["magnetometer"] = {
            {"model", "m_cal = R W (m_raw - b), R = exp([alignment_rad]x)"},
            {"hard_iron_uT", param(vec(m.hard_iron_uT), vec(m.hard_iron_sigma_uT))},
            {"soft_iron", param(mat(m.soft_iron), mat(m.soft_iron_sigma))},
            {"field_norm_uT", param(Json(m.field_norm_uT), Json(m.field_norm_sigma_uT))},
            {"alignment_rad", param(vec(m.alignment_rad), vec(m.alignment_sigma_rad))}};
    }
    if (p.accelerometer) {
        const auto& a = *p.accelerometer;
        j["accelerometer"] = {
            {"model", "a_cal = T K (a_raw - b), T lower unit-triangular"},
            {"bias_mps2", param(vec(a.bias_mps2), vec(a.bias_sigma_mps2))},
            {"scale", param(vec(a.scale), vec(a.scale_sigma))},
            {"misalignment_rad", param(vec(a.misalignment_rad), vec(a.misalignment_sigma_rad))}};
    }
    if (p.gyroscope) {
        const auto& g = *p.gyroscope;
        j["gyroscope"] = {
            {"model",
             "w_cal = T K (w_raw - b), T unit-diagonal, misalignment = T01 T02 T10 T12 T20 T21"},
            {"bias_radps", param(vec(g.bias_radps), vec(g.bias_sigma_radps))},
            {"scale", param(vec(g.scale), vec(g.scale_sigma))},
            {"misalignment_rad", param(vec(g.misalignment_rad), vec(g.misalignment_sigma_rad))}};
    }
    if (p.thermal) {
        const calib::ThermalCalibration& t = *p.thermal;
        auto axes = [](const std::array<calib::ThermalPolynomial, 3>& polys) {
            Json a = Json::array();
            for (const calib::ThermalPolynomial& q : polys)
                a.push_back({{"order", q.order},
                             {"coefficients", param(vec<4>(q.coefficients), vec<4>(q.sigma))}});
            return a;
        };
        j["thermal"] = {{"model",
                         "bias(T) = sum_k c_k (T - reference_C)^k, T clamped to min_C..max_C; "
                         "gyro absolute [rad/s], accelerometer the change from reference_C "
                         "[m/s^2]"},
                        {"reference_C", t.reference_C},
                        {"min_C", t.min_C},
                        {"max_C", t.max_C}};
        if (t.has_gyro) j["thermal"]["gyro_radps"] = axes(t.gyro_radps);
        if (t.has_accel) j["thermal"]["accel_mps2"] = axes(t.accel_mps2);
    }
    if (!p.board_rotation.isIdentity())
        j["board_rotation"] = {{"model", "v_body = R v_sensor, applied before every section"},
                               {"spec", p.board_rotation.spec},
                               {"description", p.board_rotation.description},
                               {"sensor_to_body", mat(p.board_rotation.sensor_to_body)}};
    if (p.gyroscope_noise) {
        const auto& n = *p.gyroscope_noise;
        j["gyroscope_noise"] = {
            {"model",
             "AVAR(tau) = N^2/tau + (2 ln2/pi) B^2 + K^2 tau/3 + Gauss-Markov(sigma, beta), per "
             "axis"},
            {"white_noise_radps_sqrthz",
             param(vec(n.white_noise_radps_sqrthz), vec(n.white_noise_sigma))},
            {"bias_instability_radps",
             param(vec(n.bias_instability_radps), vec(n.bias_instability_sigma))},
            {"rate_random_walk_radps_sqrts",
             param(vec(n.rate_random_walk_radps_sqrts), vec(n.rate_random_walk_sigma))},
            {"gauss_markov_sigma_radps", param(vec(n.gm_sigma_radps), vec(n.gm_sigma_sigma))},
            {"gauss_markov_beta_per_s", param(vec(n.gm_beta_per_s), vec(n.gm_beta_sigma))}};
        if (n.hasBetaInterval())
            j["gyroscope_noise"]["gauss_markov_beta_interval_95_per_s"] = {
                {"method", "profile likelihood of the block-averaged rate"},
                {"low", vec(n.gm_beta_low_per_s)},
                {"high", vec(n.gm_beta_high_per_s)}};
    }
    return j;
}

std::string formatCalibrationJson(const CalibrationProfile& p) {
    return calibrationToJson(p).dump(2) + "\n";
}

CalibrationProfile parseCalibrationJson(std::string_view text, const std::string& name) {
    Json j;
    try {
        j = Json::parse(text.begin(), text.end());
    } catch (const nlohmann::json::parse_error& e) {
        throw CalibrationFileError(name + ": not valid JSON (byte " + std::to_string(e.byte) +
                                   "): " + e.what());
    } catch (const nlohmann::json::out_of_range& e) {
        // A number beyond double's range (1e309): nlohmann's text names no file.
        throw CalibrationFileError(name + ": a number is out of range: " + e.what());
    }
    const Reader r(name);
    if (!j.is_object()) r.fail("(top level)", "must be an object");
    if (r.text(r.member(j, "schema", ""), "schema") != kCalibrationSchema)
        r.fail("schema", std::string("must be \"") + kCalibrationSchema + "\"");
    const double version = r.number(r.member(j, "schema_version", ""), "schema_version");
    if (version != std::floor(version) || version < 1 ||
        version > CalibrationProfile::kSchemaVersion)
        r.fail("schema_version", "version " + r.member(j, "schema_version", "").dump() +
                                     " is not supported (this build reads 1.." +
                                     std::to_string(CalibrationProfile::kSchemaVersion) + ")");
    CalibrationProfile p;
    if (j.contains("board")) p.board = r.text(j["board"], "board");
    if (j.contains("created_utc")) p.created_utc = r.text(j["created_utc"], "created_utc");
    if (j.contains("source")) {
        const Json& s = j["source"];
        p.source.file = r.text(r.member(s, "file", "source"), "source.file");
        const double n = r.number(r.member(s, "samples", "source"), "source.samples");
        if (n < 0 || n != std::floor(n)) r.fail("source.samples", "must be a whole number");
        p.source.samples = static_cast<std::size_t>(n);
        p.source.t_begin_s = r.number(r.member(s, "t_begin_s", "source"), "source.t_begin_s");
        p.source.t_end_s = r.number(r.member(s, "t_end_s", "source"), "source.t_end_s");
    }
    if (j.contains("magnetometer")) {
        const Json& s = j["magnetometer"];
        calib::MagnetometerCalibration m;
        r.param(s, "hard_iron_uT", "magnetometer", m.hard_iron_uT, m.hard_iron_sigma_uT,
                &Reader::vec3);
        r.param(s, "soft_iron", "magnetometer", m.soft_iron, m.soft_iron_sigma, &Reader::mat3);
        r.param(s, "field_norm_uT", "magnetometer", m.field_norm_uT, m.field_norm_sigma_uT,
                &Reader::number);
        if (version >= 2)
            r.param(s, "alignment_rad", "magnetometer", m.alignment_rad, m.alignment_sigma_rad,
                    &Reader::vec3);
        p.magnetometer = m;
    }
    if (j.contains("accelerometer")) {
        const Json& s = j["accelerometer"];
        calib::AccelerometerCalibration a;
        r.param(s, "bias_mps2", "accelerometer", a.bias_mps2, a.bias_sigma_mps2, &Reader::vec3);
        r.param(s, "scale", "accelerometer", a.scale, a.scale_sigma, &Reader::vec3);
        r.param(s, "misalignment_rad", "accelerometer", a.misalignment_rad,
                a.misalignment_sigma_rad, &Reader::vec3);
        p.accelerometer = a;
    }
    if (j.contains("gyroscope")) {
        const Json& s = j["gyroscope"];
        calib::GyroCalibration g;
        r.param(s, "bias_radps", "gyroscope", g.bias_radps, g.bias_sigma_radps, &Reader::vec3);
        r.param(s, "scale", "gyroscope", g.scale, g.scale_sigma, &Reader::vec3);
        if (version >= 2) {
            r.param(s, "misalignment_rad", "gyroscope", g.misalignment_rad,
                    g.misalignment_sigma_rad, &Reader::vec6);
        } else if ((g.scale.array() > 0.0).all()) {
            // Version 1 stored S of w_cal = S^-1 (w_raw - b): K = 1 / S, sigma_K = sigma_S / S^2.
            g.scale_sigma = g.scale_sigma.cwiseQuotient(g.scale.cwiseAbs2());
            g.scale = g.scale.cwiseInverse();
        }
        p.gyroscope = g;
    }
    if (j.contains("gyroscope_noise")) {
        const Json& s = j["gyroscope_noise"];
        const std::string f = "gyroscope_noise";
        calib::GyroNoiseCalibration n;
        r.param(s, "white_noise_radps_sqrthz", f, n.white_noise_radps_sqrthz, n.white_noise_sigma,
                &Reader::vec3);
        r.param(s, "bias_instability_radps", f, n.bias_instability_radps, n.bias_instability_sigma,
                &Reader::vec3);
        r.param(s, "rate_random_walk_radps_sqrts", f, n.rate_random_walk_radps_sqrts,
                n.rate_random_walk_sigma, &Reader::vec3);
        r.param(s, "gauss_markov_sigma_radps", f, n.gm_sigma_radps, n.gm_sigma_sigma,
                &Reader::vec3);
        r.param(s, "gauss_markov_beta_per_s", f, n.gm_beta_per_s, n.gm_beta_sigma, &Reader::vec3);
        if (s.contains("gauss_markov_beta_interval_95_per_s")) {  // optional: older profiles
            const std::string fi = f + ".gauss_markov_beta_interval_95_per_s";
            const Json& i = s["gauss_markov_beta_interval_95_per_s"];
            n.gm_beta_low_per_s = r.vec3(r.member(i, "low", fi), fi + ".low");
            n.gm_beta_high_per_s = r.vec3(r.member(i, "high", fi), fi + ".high");
        }
        p.gyroscope_noise = n;
    }
    if (j.contains("thermal")) {
        const Json& s = j["thermal"];
        calib::ThermalCalibration t;
        t.reference_C = r.number(r.member(s, "reference_C", "thermal"), "thermal.reference_C");
        t.min_C = r.number(r.member(s, "min_C", "thermal"), "thermal.min_C");
        t.max_C = r.number(r.member(s, "max_C", "thermal"), "thermal.max_C");
        if (!(t.min_C >= kMinTemperature_C && t.max_C <= kMaxTemperature_C && t.min_C < t.max_C))
            r.fail("thermal.min_C", "the range must lie within -60..150 deg C, min below max");
        if (!(t.reference_C >= t.min_C && t.reference_C <= t.max_C))
            r.fail("thermal.reference_C", "must lie within min_C..max_C");
        auto axes = [&](const char* key, std::array<calib::ThermalPolynomial, 3>& polys) {
            const std::string f = std::string("thermal.") + key;
            const Json& a = s[key];
            if (!a.is_array() || a.size() != 3) r.fail(f, "must be an array of three axes");
            for (std::size_t i = 0; i < 3; ++i) {
                const std::string fi = f + "[" + std::to_string(i) + "]";
                const double order = r.number(r.member(a[i], "order", fi), fi + ".order");
                if (order != std::floor(order) || order < 0 || order > 3)
                    r.fail(fi + ".order", "must be 0, 1, 2 or 3");
                polys[i].order = static_cast<int>(order);
                r.param(a[i], "coefficients", fi, polys[i].coefficients, polys[i].sigma,
                        &Reader::vector<4>);
            }
        };
        if ((t.has_gyro = s.contains("gyro_radps"))) axes("gyro_radps", t.gyro_radps);
        if ((t.has_accel = s.contains("accel_mps2"))) axes("accel_mps2", t.accel_mps2);
        p.thermal = t;
    }
    if (j.contains("board_rotation")) {
        const Json& s = j["board_rotation"];
        const std::string spec =
            r.text(r.member(s, "spec", "board_rotation"), "board_rotation.spec");
        try {
            p.board_rotation = calib::parseBoardRotation(spec);
        } catch (const std::invalid_argument& e) {
            r.fail("board_rotation.spec", e.what());
        }
        if (s.contains("sensor_to_body")) {
            const Eigen::Matrix3d m = r.mat3(s["sensor_to_body"], "board_rotation.sensor_to_body");
            if (!m.isApprox(p.board_rotation.sensor_to_body, 1e-9))
                r.fail("board_rotation.sensor_to_body", "is not the rotation '" + spec + "' names");
        }
    }
    if (!p.magnetometer && !p.accelerometer && !p.gyroscope && !p.gyroscope_noise && !p.thermal)
        r.fail("(top level)",
               "has no magnetometer, accelerometer, gyroscope, gyroscope_noise or thermal section");
    const std::string invalid = calib::validationError(p);
    if (!invalid.empty()) throw CalibrationFileError(name + ": " + invalid);
    return p;
}

CalibrationProfile readCalibrationProfile(const std::string& path) {
    return parseCalibrationJson(readWholeFile(path), path);
}

std::vector<QualityGate> qualityGates(const nlohmann::json& quality) {
    std::vector<QualityGate> gates;
    if (!quality.is_object()) return gates;
    for (const auto& [name, section] : quality.items()) {
        if (!section.is_object() || !section.contains("passed") || !section["passed"].is_boolean())
            continue;
        QualityGate g;
        g.section = name;
        g.passed = section["passed"].get<bool>();
        if (section.contains("verdict") && section["verdict"].is_string())
            g.verdict = section["verdict"].get<std::string>();
        gates.push_back(g);
    }
    return gates;
}

LogCorrectedSections logCorrectedSections(const nlohmann::json& quality) {
    LogCorrectedSections out;
    if (!quality.is_object() || !quality.contains(kLogCorrectedKey)) return out;
    const nlohmann::json& sections = quality[kLogCorrectedKey];
    if (!sections.is_object()) return out;
    for (const auto& [name, parameters] : sections.items()) {
        std::vector<std::string>& by = out[name];
        if (parameters.is_array())
            for (const auto& p : parameters)
                if (p.is_string()) by.push_back(p.get<std::string>());
    }
    return out;
}

std::string logResidualRefusal(const LogCorrectedSections& corrected,
                               const calib::CalibrationProfile& profile, bool magnetometer_only) {
    for (const auto& [section, present] :
         {std::pair{"magnetometer", profile.magnetometer.has_value()},
          std::pair{"accelerometer", profile.accelerometer.has_value() && !magnetometer_only},
          std::pair{"gyroscope", profile.gyroscope.has_value() && !magnetometer_only},
          std::pair{"thermal", profile.thermal.has_value() && !magnetometer_only}}) {
        const auto it = corrected.find(section);
        if (!present || it == corrected.end()) continue;
        return std::string("its ") + section +
               (std::string(section) == "thermal" ? " section" : "") +
               " was fitted to readings the board's stored calibration had already corrected "
               "(" +
               flightlog::joinedCorrections(it->second) +
               "): it is what is left on top of that calibration, and written to the board it "
               "would replace it. Calibrate from the board's raw readings (a session recorded "
               "from a board that streams them, or a log taken with that calibration reset)";
    }
    return {};
}

nlohmann::ordered_json calibrationToJson(const calib::CalibrationProfile& profile,
                                         const LogCorrectedSections& corrected) {
    nlohmann::ordered_json j = calibrationToJson(profile);
    if (!corrected.empty()) j["quality"][kLogCorrectedKey] = corrected;
    return j;
}

nlohmann::json readQualitySection(const std::string& path) {
    const nlohmann::json j = nlohmann::json::parse(readWholeFile(path), nullptr, false);
    if (j.is_discarded()) throw CalibrationFileError(path + ": not JSON");
    return j.is_object() && j.contains("quality") ? j["quality"] : nlohmann::json();
}

std::vector<QualityGate> readQualityGates(const std::string& path) {
    return qualityGates(readQualitySection(path));
}

std::string failedGates(const std::vector<QualityGate>& gates) {
    std::string text;
    for (const QualityGate& g : gates) {
        if (g.passed) continue;
        if (!text.empty()) text += "; ";
        text += g.section + (g.verdict.empty() ? "" : " (" + g.verdict + ")");
    }
    return text;
}

void writeCalibrationJson(const Json& json, const std::string& path) {
    writeFileAtomically(path, json.dump(2) + "\n");
}

void writeCalibrationProfile(const CalibrationProfile& profile, const std::string& path,
                             const LogCorrectedSections& corrected) {
    const std::string invalid = calib::validationError(profile);
    if (!invalid.empty())
        throw std::invalid_argument("refusing to write an invalid profile: " + invalid);
    writeCalibrationJson(calibrationToJson(profile, corrected), path);
}

std::string utcNowIso8601() {
    return QDateTime::currentDateTimeUtc().toString(Qt::ISODate).toStdString();
}

}  // namespace imuwb::io

namespace imuwb::io {

std::vector<ComparisonField> comparisonFields(const calib::ProfileComparison& c) {
    const std::pair<const char*, std::pair<const char*, const std::optional<double>*>> rows[] = {
        {"mag_hard_iron_err_pct_field",
         {"magnetometer hard iron       % of the field", &c.mag_hard_iron_err_pct_field}},
        {"mag_soft_iron_max_err_pct",
         {"magnetometer soft iron       % (largest entry, det W = 1)",
          &c.mag_soft_iron_max_err_pct}},
        {"mag_field_norm_err_pct", {"magnetometer field norm      %", &c.mag_field_norm_err_pct}},
        {"mag_alignment_err_deg", {"magnetometer alignment       deg", &c.mag_alignment_err_deg}},
        {"mag_heading_err_rms_deg",
         {"heading error RMS            deg", &c.mag_heading_err_rms_deg}},
        {"mag_heading_err_max_deg",
         {"heading error max            deg", &c.mag_heading_err_max_deg}},
        {"accel_bias_max_err_mg",
         {"accelerometer bias           mg (largest axis)", &c.accel_bias_max_err_mg}},
        {"accel_scale_max_err_pct", {"accelerometer scale          %", &c.accel_scale_max_err_pct}},
        {"accel_misalignment_max_err_deg",
         {"accelerometer misalignment   deg", &c.accel_misalignment_max_err_deg}},
        {"gyro_bias_max_err_dps", {"gyro bias                    deg/s", &c.gyro_bias_max_err_dps}},
        {"gyro_scale_max_err_pct", {"gyro scale                   %", &c.gyro_scale_max_err_pct}},
        {"gyro_misalignment_max_err_deg",
         {"gyro misalignment            deg", &c.gyro_misalignment_max_err_deg}},
        {"gyro_white_noise_max_err_pct",
         {"gyro white noise             %", &c.gyro_white_noise_max_err_pct}},
        {"gyro_gm_sigma_max_err_pct",
         {"gyro Gauss-Markov sigma      %", &c.gyro_gm_sigma_max_err_pct}},
        {"gyro_beta_max_err_pct", {"gyro Gauss-Markov beta       %", &c.gyro_beta_max_err_pct}},
    };
    std::vector<ComparisonField> out;
    for (const auto& [key, rest] : rows)
        if (*rest.second) out.push_back({key, rest.first, **rest.second});
    return out;
}

nlohmann::ordered_json comparisonJson(const calib::ProfileComparison& c) {
    nlohmann::ordered_json j = nlohmann::ordered_json::object();
    for (const ComparisonField& f : comparisonFields(c)) j[f.key] = f.value;
    return j;
}

}  // namespace imuwb::io
