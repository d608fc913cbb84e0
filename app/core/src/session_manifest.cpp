// SPDX-License-Identifier: GPL-3.0-or-later
#include "imuwb/io/session_manifest.h"

#include <cmath>
#include <filesystem>
#include <set>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "imuwb/io/atomic_file.h"
#include "imuwb/io/board_id.h"

namespace imuwb::io {

namespace {
constexpr const char* kFormat = "imu-workbench multi-device session";
using nlohmann::json;

[[noreturn]] void fail(const std::string& path, const std::string& where, const std::string& what) {
    throw std::runtime_error(path + ": " + where + ": " + what);
}

std::string text(const json& j, const char* key, const std::string& path, const std::string& where,
                 bool required) {
    if (!j.contains(key)) {
        if (required) fail(path, where, std::string("missing \"") + key + "\"");
        return {};
    }
    if (!j[key].is_string()) fail(path, where + "." + key, "must be a string");
    return j[key].get<std::string>();
}

// A finite number, or nothing for null / absent.
std::optional<double> number(const json& j, const char* key, const std::string& path,
                             const std::string& where) {
    if (!j.contains(key) || j[key].is_null()) return std::nullopt;
    if (!j[key].is_number() || !std::isfinite(j[key].get<double>()))
        fail(path, where + "." + key, "must be a finite number");
    return j[key].get<double>();
}

json orNull(const std::optional<double>& x) {
    return x && std::isfinite(*x) ? json(*x) : json(nullptr);
}
json orNull(double x) { return std::isfinite(x) ? json(x) : json(nullptr); }
}  // namespace

std::optional<std::string> deviceNameError(const std::string& name) {
    if (name.empty() || name.size() > 40)
        return "a device name must be 1 to 40 characters, not " + std::to_string(name.size());
    for (const char c : name)
        if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-'))
            return "a device name may hold only A-Z a-z 0-9 _ -, not '" + std::string(1, c) +
                   "' (in '" + name + "')";
    return std::nullopt;
}

const SessionDevice* SessionManifest::device(const std::string& name) const {
    for (const SessionDevice& d : devices)
        if (d.name == name) return &d;
    return nullptr;
}

const SessionDevice& SessionManifest::board() const {
    for (const SessionDevice& d : devices)
        if (d.role == "board") return d;
    throw std::logic_error("a manifest without a board");  // readManifest refuses those
}

const SessionDevice* SessionManifest::referenceOf(const std::string& board_name) const {
    for (const SessionDevice& d : devices)
        if (d.role == "reference" && d.reference_of == board_name) return &d;
    return nullptr;
}

const StoredAlignment* SessionManifest::alignment(const std::string& reference) const {
    for (const StoredAlignment& a : alignments)
        if (a.reference == reference) return &a;
    return nullptr;
}

bool isMultiDeviceSession(const std::string& path) {
    std::error_code ec;
    const std::filesystem::path p(path);
    if (std::filesystem::is_directory(p, ec))
        return std::filesystem::exists(p / kManifestFileName, ec);
    return p.filename() == kManifestFileName;
}

std::string manifestPath(const std::string& path) {
    std::error_code ec;
    if (std::filesystem::is_directory(path, ec))
        return (std::filesystem::path(path) / kManifestFileName).string();
    return path;
}

SessionManifest readManifest(const std::string& path) {
    json j;
    try {
        j = json::parse(readWholeFile(path));
    } catch (const json::parse_error& e) {
        fail(path, "not JSON", e.what());
    }
    if (!j.is_object() || text(j, "format", path, "manifest", true) != kFormat)
        fail(path, "format",
             std::string("not a multi-device session manifest (\"format\": \"") + kFormat + "\")");
    if (!j.contains("version") || j["version"] != 1)
        fail(path, "version", "this workbench reads version 1");
    SessionManifest m;
    m.recorded_utc = text(j, "recorded_utc", path, "manifest", false);
    if (!j.contains("devices") || !j["devices"].is_array() || j["devices"].empty())
        fail(path, "devices", "must be a list of at least one device");
    std::set<std::string> names;
    for (std::size_t i = 0; i < j["devices"].size(); ++i) {
        const json& d = j["devices"][i];
        const std::string where = "devices[" + std::to_string(i) + "]";
        if (!d.is_object()) fail(path, where, "must be an object");
        SessionDevice dev;
        dev.name = text(d, "name", path, where, true);
        if (const auto why = deviceNameError(dev.name)) fail(path, where + ".name", *why);
        if (!names.insert(dev.name).second)
            fail(path, where + ".name", "'" + dev.name + "' names two devices");
        dev.port = text(d, "port", path, where, false);
        dev.protocol = text(d, "protocol", path, where, false);
        dev.role = text(d, "role", path, where, true);
        if (dev.role != "board" && dev.role != "reference")
            fail(path, where + ".role", "must be board or reference, not '" + dev.role + "'");
        dev.reference_of = text(d, "reference_of", path, where, dev.role == "reference");
        dev.first_sample_host_s = number(d, "first_sample_host_s", path, where);
        dev.device_clock_at_first_sample_s =
            number(d, "device_clock_at_first_sample_s", path, where);
        dev.identity = text(d, "identity", path, where, false);
        if (!dev.identity.empty())
            if (const auto why = boardIdError(dev.identity)) fail(path, where + ".identity", *why);
        m.devices.push_back(dev);
    }
    bool any_board = false;
    for (std::size_t i = 0; i < m.devices.size(); ++i) {
        const SessionDevice& d = m.devices[i];
        any_board = any_board || d.role == "board";
        if (d.role != "reference") continue;
        const SessionDevice* b = m.device(d.reference_of);
        if (!b || b->role != "board")
            fail(path, "devices[" + std::to_string(i) + "].reference_of",
                 "'" + d.reference_of + "' is not a board of this session");
    }
    if (!any_board) fail(path, "devices", "no device has the role board");
    if (j.contains("alignments")) {
        if (!j["alignments"].is_array()) fail(path, "alignments", "must be a list");
        for (std::size_t i = 0; i < j["alignments"].size(); ++i) {
            const json& a = j["alignments"][i];
            const std::string where = "alignments[" + std::to_string(i) + "]";
            if (!a.is_object()) fail(path, where, "must be an object");
            StoredAlignment s;
            s.reference = text(a, "reference", path, where, true);
            s.board = text(a, "board", path, where, true);
            if (!m.device(s.reference) || !m.device(s.board))
                fail(path, where, "names a device the session does not have");
            s.refused = text(a, "refused", path, where, false);
            if (s.refused.empty()) {
                auto need = [&](const char* key) {
                    const auto x = number(a, key, path, where);
                    if (!x) fail(path, where, std::string("missing \"") + key + "\"");
                    return *x;
                };
                s.clock_t0_s = need("clock_t0_s");
                s.clock_offset_s = need("clock_offset_s");
                s.clock_offset_sigma_s = need("clock_offset_sigma_s");
                s.clock_drift = need("clock_drift");
                s.clock_drift_sigma = need("clock_drift_sigma");
                s.device_clock_offset_s =
                    number(a, "device_clock_offset_s", path, where).value_or(std::nan(""));
                if (!a.contains("reference_to_board_wxyz") ||
                    !a["reference_to_board_wxyz"].is_array() ||
                    a["reference_to_board_wxyz"].size() != 4)
                    fail(path, where + ".reference_to_board_wxyz", "must be 4 numbers");
                double q[4];
                for (int k = 0; k < 4; ++k) {
                    const json& v = a["reference_to_board_wxyz"][k];
                    if (!v.is_number() || !std::isfinite(v.get<double>()))
                        fail(path, where + ".reference_to_board_wxyz", "must be 4 numbers");
                    q[k] = v.get<double>();
                }
                s.reference_to_board = Quat(q[0], q[1], q[2], q[3]);
                const double norm = s.reference_to_board.norm();
                if (std::abs(norm - 1.0) > 1e-6)
                    fail(path, where + ".reference_to_board_wxyz",
                         "not a unit quaternion (norm " + std::to_string(norm) + ")");
                if (a.contains("mounting_sigma_rad")) {
                    const json& v = a["mounting_sigma_rad"];
                    if (!v.is_array() || v.size() != 3)
                        fail(path, where + ".mounting_sigma_rad", "must be 3 numbers");
                    for (int k = 0; k < 3; ++k) {
                        if (!v[k].is_number() || !(v[k].get<double>() >= 0.0))
                            fail(path, where + ".mounting_sigma_rad",
                                 "must be 3 numbers, none negative");
                        s.mounting_sigma_rad[k] = v[k].get<double>();
                    }
                }
                s.heading_offset_rad = need("heading_offset_rad");
                s.heading_offset_sigma_rad = need("heading_offset_sigma_rad");
                s.heading_from = text(a, "heading_from", path, where, false);
            }
            m.alignments.push_back(s);
        }
    }
    return m;
}

std::string manifestJson(const SessionManifest& m) {
    json j;
    j["format"] = kFormat;
    j["version"] = 1;
    j["recorded_utc"] = m.recorded_utc;
    j["host_clock"] = "steady clock, s since the session started (every device's host_time_s)";
    j["devices"] = json::array();
    for (const SessionDevice& d : m.devices) {
        json e = {{"name", d.name},
                  {"port", d.port},
                  {"protocol", d.protocol},
                  {"role", d.role},
                  {"csv", d.csv()},
                  {"raw", d.raw()},
                  {"first_sample_host_s", orNull(d.first_sample_host_s)},
                  {"device_clock_at_first_sample_s", orNull(d.device_clock_at_first_sample_s)}};
        if (d.role == "reference") e["reference_of"] = d.reference_of;
        if (!d.identity.empty()) e["identity"] = d.identity;
        j["devices"].push_back(e);
    }
    j["alignments"] = json::array();
    for (const StoredAlignment& a : m.alignments) {
        json e = {{"reference", a.reference}, {"board", a.board}};
        if (!a.refused.empty()) {
            e["refused"] = a.refused;
        } else {
            const Quat q = a.reference_to_board.normalized();
            e.update(
                {{"clock_t0_s", a.clock_t0_s},
                 {"clock_offset_s", a.clock_offset_s},
                 {"clock_offset_sigma_s", a.clock_offset_sigma_s},
                 {"clock_drift", a.clock_drift},
                 {"clock_drift_sigma", a.clock_drift_sigma},
                 {"device_clock_offset_s", orNull(a.device_clock_offset_s)},
                 {"reference_to_board_wxyz", {q.w(), q.x(), q.y(), q.z()}},
                 {"mounting_sigma_rad",
                  {a.mounting_sigma_rad.x(), a.mounting_sigma_rad.y(), a.mounting_sigma_rad.z()}},
                 {"heading_offset_rad", a.heading_offset_rad},
                 {"heading_offset_sigma_rad", a.heading_offset_sigma_rad},
                 {"heading_from", a.heading_from}});
        }
        j["alignments"].push_back(e);
    }
    return j.dump(2) + "\n";
}

void writeManifest(const SessionManifest& m, const std::string& path) {
    writeFileAtomically(path, manifestJson(m));
}

}  // namespace imuwb::io
