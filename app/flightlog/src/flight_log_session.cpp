// SPDX-License-Identifier: GPL-3.0-or-later
#include "imuwb/flightlog/flight_log_session.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "imuwb/protocol/decoder.h"
#include "log_series.h"

namespace imuwb::flightlog {

namespace {

std::optional<Series> readSeries(const UlogLog& log, const std::string& topic,
                                 const std::vector<std::string>& fields, double scale = 1.0) {
    const auto subs = log.topic(topic);
    if (subs.empty() || subs.front()->data.empty()) return std::nullopt;
    const UlogSubscription& s = *subs.front();
    std::vector<UlogFieldRef> refs;
    for (const std::string& f : fields) {
        const auto r = log.field(*s.format, f);
        if (!r) return std::nullopt;
        refs.push_back(*r);
    }
    Series out;
    for (const std::size_t p : s.data) {
        std::vector<double> v;
        for (const UlogFieldRef& r : refs) v.push_back(scale * log.value(p, r));
        out.add(static_cast<double>(log.timestamp(p)) * 1e-6, std::move(v));
    }
    return out;
}

std::vector<std::string> indexed(const std::string& name, int n) {
    std::vector<std::string> out;
    for (int i = 0; i < n; ++i) out.push_back(name + "[" + std::to_string(i) + "]");
    return out;
}

}  // namespace

Session ulogSession(const UlogLog& log, FlightLogReport* report) {
    FlightLogReport local;
    FlightLogReport& r = report ? *report : local;
    r.problems = log.problems;
    LogSeries in;
    auto imu = readSeries(log, "sensor_combined", [] {
        auto f = indexed("gyro_rad", 3);
        const auto a = indexed("accelerometer_m_s2", 3);
        f.insert(f.end(), a.begin(), a.end());
        return f;
    }());
    if (!imu) throw UlogError("no sensor_combined data (gyro_rad, accelerometer_m_s2) in the log");
    in.imu = std::move(*imu);
    in.imu.dropWildEnds();
    constexpr double kUtPerGauss = 100.0;
    in.mag_uT = readSeries(log, "vehicle_magnetometer", indexed("magnetometer_ga", 3), kUtPerGauss);
    if (in.mag_uT) {
        char note[200];
        std::snprintf(note, sizeof note,
                      "magnetometer: vehicle_magnetometer.magnetometer_ga, %zu readings, each on "
                      "the first sensor_combined sample at or after it (zero between readings)",
                      in.mag_uT->t_s.size());
        r.notes.push_back(note);
    } else if ((in.mag_uT = readSeries(log, "sensor_combined", indexed("magnetometer_ga", 3),
                                       kUtPerGauss))) {
        in.mag_at_imu_rate = true;
        r.notes.push_back("magnetometer: sensor_combined.magnetometer_ga (an older log)");
    } else {
        r.notes.push_back("no magnetometer in the log: mag is zero");
    }
    // The IMU's temperature (issue 13): sensor_gyro's, else sensor_accel's, held from each
    // reading to the next (it changes over seconds; the topics come at the sensor's own rate).
    in.temperature_C = readSeries(log, "sensor_gyro", {"temperature"});
    const char* temperature_topic = "sensor_gyro";
    if (!in.temperature_C) {
        in.temperature_C = readSeries(log, "sensor_accel", {"temperature"});
        temperature_topic = "sensor_accel";
    }
    if (in.temperature_C)
        r.notes.push_back(std::string("temperature: ") + temperature_topic +
                          ".temperature, held from each reading to the next");
    Session s;
    s.setMetadata("source", "PX4 ULog");
    if (const auto it = log.info.find("sys_name"); it != log.info.end())
        s.setMetadata("board",
                      it->second + (log.info.count("ver_hw") ? " " + log.info.at("ver_hw") : ""));
    if ((in.reference = readSeries(log, "vehicle_attitude", indexed("q", 4)))) {
        r.notes.push_back("reference: vehicle_attitude.q (PX4's EKF2), slerped onto the IMU times");
        s.setMetadata("reference", "PX4's EKF2 (vehicle_attitude)");
    }
    if ((in.truth = readSeries(log, "vehicle_attitude_groundtruth", indexed("q", 4)))) {
        r.notes.push_back("truth: vehicle_attitude_groundtruth.q, slerped onto the IMU times");
        s.setMetadata("truth", "the simulator's ground truth (vehicle_attitude_groundtruth)");
    }
    if (const auto it = log.parameters.find("EKF2_MAG_DECL"); it != log.parameters.end()) {
        in.declination_deg = it->second;
        in.declination_parameter = "EKF2_MAG_DECL";
    }
    sessionFromSeries(in, s, r);
    if (s.samples.empty()) throw UlogError("sensor_combined has no finite sample");
    recordLoggedCorrections(s, calibrationParameters(log));
    return s;
}

std::vector<StoredParameter> calibrationParameters(const UlogLog& log) {
    std::vector<StoredParameter> out;
    for (const auto& [name, value] : log.parameters)
        if (name.rfind("CAL_MAG", 0) == 0 || name.rfind("CAL_ACC", 0) == 0 ||
            name.rfind("CAL_GYRO", 0) == 0 || name.rfind("SENS_BOARD_", 0) == 0 ||
            name == "TC_A_ENABLE" || name == "TC_G_ENABLE" || name == "TC_M_ENABLE")
            out.push_back({name, value, log.integer_parameters.count(name) > 0});
    return out;
}

namespace {
// The stored parameters that correct a log's readings of `sensor`, each with its identity
// value. PX4's slot 0 need not be the sensor the log's instance 0 came from (CAL_*n_ID says
// which device a slot holds), so every slot is taken; ArduPilot's first compass and IMU are
// the log's instance 0.
std::vector<std::pair<std::string, double>> correctionParameters(const std::string& sensor) {
    // "#" stands for each of the axes X, Y, Z, "@" for each of PX4's calibration slots 0..3.
    constexpr int kPx4Slots = 4;
    std::vector<std::pair<std::string, double>> patterns;
    if (sensor == "magnetometer")
        patterns = {{"CAL_MAG@_#OFF", 0.0}, {"CAL_MAG@_#SCALE", 1.0}, {"CAL_MAG@_#ODIAG", 0.0},
                    {"COMPASS_OFS_#", 0.0}, {"COMPASS_DIA_#", 1.0},   {"COMPASS_ODI_#", 0.0},
                    {"COMPASS_SCALE", 1.0}, {"COMPASS_MOTCT", 0.0},   {"TC_M_ENABLE", 0.0}};
    else if (sensor == "accelerometer")
        patterns = {{"CAL_ACC@_#OFF", 0.0}, {"CAL_ACC@_#SCALE", 1.0},  {"INS_ACCOFFS_#", 0.0},
                    {"INS_ACCSCAL_#", 1.0}, {"INS_TCAL1_ENABLE", 0.0}, {"TC_A_ENABLE", 0.0}};
    else if (sensor == "gyroscope")
        patterns = {{"CAL_GYRO@_#OFF", 0.0},
                    {"INS_GYROFFS_#", 0.0},
                    {"INS_TCAL1_ENABLE", 0.0},
                    {"TC_G_ENABLE", 0.0}};
    std::vector<std::pair<std::string, double>> out;
    for (const auto& [pattern, identity] : patterns) {
        const std::size_t slot = pattern.find('@'), axis = pattern.find('#');
        for (int n = 0; n < (slot == std::string::npos ? 1 : kPx4Slots); ++n)
            for (const char a : std::string(axis == std::string::npos ? "-" : "XYZ")) {
                std::string name = pattern;
                if (slot != std::string::npos) name[slot] = static_cast<char>('0' + n);
                if (axis != std::string::npos) name[axis] = a;
                out.emplace_back(std::move(name), identity);
            }
    }
    return out;
}

const StoredParameter* findStored(const std::vector<StoredParameter>& stored,
                                  const std::string& name) {
    const auto it = std::find_if(stored.begin(), stored.end(),
                                 [&](const StoredParameter& p) { return p.name == name; });
    return it == stored.end() ? nullptr : &*it;
}
}  // namespace

std::vector<std::string> logCorrections(const std::vector<StoredParameter>& stored,
                                        const std::string& sensor) {
    std::vector<std::string> out;
    for (const auto& [name, identity] : correctionParameters(sensor)) {
        const StoredParameter* p = findStored(stored, name);
        if (!p) continue;
        // ArduPilot keeps an unset COMPASS_DIA_* (and COMPASS_SCALE) at 0 and reads it as 1.
        const bool unset_scale =
            identity == 1.0 && p->value == 0.0 && name.rfind("COMPASS_", 0) == 0;
        if (std::abs(p->value - identity) <= 1e-6 || unset_scale) continue;
        char text[96];
        std::snprintf(text, sizeof text, "%s=%.6g", name.c_str(), p->value);
        out.push_back(text);
    }
    return out;
}

namespace {
constexpr const char* kSensors[] = {"magnetometer", "accelerometer", "gyroscope"};
constexpr const char* kNoCorrection = "none";
// A telemetry log without the parameters' download: an autopilot sends its IMU messages
// corrected (ArduPilot's RAW_IMU, PX4's HIGHRES_IMU) by a calibration the log does not hold.
const std::string kTelemetryCorrection =
    std::string(protocol::kAutopilotCalibration) + " (a telemetry log does not carry it)";
constexpr const char* kNoParameters = "taken as corrected: the log holds no ";
}  // namespace

std::string joinedCorrections(const std::vector<std::string>& parameters) {
    std::string text;
    for (const std::string& p : parameters) text += (text.empty() ? "" : ", ") + p;
    return text;
}

std::string loggedCorrectionsKey(const std::string& sensor) {
    return sensor + "_logged_corrected_by";
}

void recordLoggedCorrections(Session& session, const std::vector<StoredParameter>& stored) {
    for (const char* sensor : kSensors) {
        const auto names = correctionParameters(sensor);
        const bool any_stored = std::any_of(names.begin(), names.end(), [&](const auto& n) {
            return findStored(stored, n.first) != nullptr;
        });
        // "none" says the parameters are there and the identity; without them (a log cut
        // before its PARM messages, a segment extracted from one) nothing says the readings
        // were not corrected.
        const std::string by =
            any_stored ? joinedCorrections(logCorrections(stored, sensor))
                       : std::string(kNoParameters) + sensor + " calibration parameters";
        session.setMetadata(loggedCorrectionsKey(sensor), by.empty() ? kNoCorrection : by);
    }
}

std::vector<std::string> loggedCorrections(const Session& session, const std::string& sensor) {
    if (const std::string* by = session.findMetadata(loggedCorrectionsKey(sensor))) {
        if (*by == kNoCorrection) return {};
        // One sentence, not a list: an autopilot's (a live stream's, a telemetry log's) and a
        // log's without parameters.
        if (by->rfind(protocol::kAutopilotCalibration, 0) == 0 || by->rfind(kNoParameters, 0) == 0)
            return {*by};
        std::vector<std::string> out;
        for (std::size_t at = 0; at < by->size();) {
            const std::size_t comma = std::min(by->find(", ", at), by->size());
            if (comma > at) out.push_back(by->substr(at, comma - at));
            at = comma + 2;
        }
        return out;
    }
    const std::string* source = session.findMetadata("source");
    if (!source) return {};
    if (*source == "PX4 ULog" || *source == "ArduPilot DataFlash log")
        return {"the stored calibration of the " + *source +
                " it was converted from (the file does not carry it)"};
    if (source->rfind("MAVLink telemetry log", 0) == 0) return {kTelemetryCorrection};
    return {};
}

SessionMetadata streamCorrections(const std::string& by) {
    SessionMetadata out;
    if (by.empty()) return out;
    for (const char* sensor : kSensors) out.emplace_back(loggedCorrectionsKey(sensor), by);
    return out;
}

void mergeCorrections(std::vector<std::string>& into, const std::vector<std::string>& from) {
    for (const std::string& p : from)
        if (std::find(into.begin(), into.end(), p) == into.end()) into.push_back(p);
}

std::vector<std::string> sectionCorrections(const Session& session, const std::string& section) {
    if (section != "thermal") return loggedCorrections(session, section);
    std::vector<std::string> by = loggedCorrections(session, "gyroscope");
    mergeCorrections(by, loggedCorrections(session, "accelerometer"));
    return by;
}

Session tlogSession(const std::vector<std::uint8_t>& bytes, const std::string& name,
                    FlightLogReport* report) {
    auto decoder = protocol::makeDecoder("mavlink");
    protocol::DecodedBatch batch;
    Session s;
    s.setMetadata("source", "MAVLink telemetry log " + name);
    for (const char* sensor : kSensors)
        s.setMetadata(loggedCorrectionsKey(sensor), kTelemetryCorrection);
    bool any_reference = false;
    auto take = [&] {
        for (const auto& d : batch.samples) {
            if (!s.samples.empty() && d.sample.t_s <= s.samples.back().t_s) continue;
            s.samples.push_back(d.sample);
            s.reference.push_back(d.reference ? *d.reference : missingAttitude());
            any_reference = any_reference || d.reference.has_value();
        }
    };
    std::size_t at = 0;
    // Records: u64 big-endian time [us], then one frame; the frame's length from its header.
    while (at + 8 + 2 <= bytes.size()) {
        const std::uint8_t start = bytes[at + 8];
        const std::size_t header = start == 0xFD ? 10 : 6;
        if ((start != 0xFE && start != 0xFD) || at + 8 + header > bytes.size()) {
            ++at;  // damage: step until a record lines up again
            continue;
        }
        const std::size_t length = bytes[at + 9];
        const bool signed_v2 = start == 0xFD && (bytes[at + 10] & 0x01);
        const std::size_t total = header + length + 2 + (signed_v2 ? 13 : 0);
        const std::size_t end = std::min(bytes.size(), at + 8 + total);
        batch.clear();
        decoder->feed(std::span(bytes).subspan(at + 8, end - at - 8), batch);
        take();
        at = end;
    }
    batch.clear();
    decoder->finish(batch);
    take();
    if (s.samples.empty())
        throw UlogError(name + ": no RAW_IMU, SCALED_IMU or HIGHRES_IMU message");
    // A ground station downloads the parameters when it connects, and its log keeps them
    // (PARAM_VALUE): then they say what corrected the readings, as a flight log's do.
    const std::vector<StoredParameter> stored = decoder->parameters();
    if (!stored.empty()) recordLoggedCorrections(s, stored);
    // ArduPilot's ATTITUDE is the vehicle's, turned by the trim the parameters carry.
    const auto trim = any_reference ? ardupilotTrim([&](const std::string& name) {
        for (const StoredParameter& p : stored)
            if (p.name == name) return std::optional(p.value);
        return std::optional<double>();
    })
                                    : std::nullopt;
    if (trim)
        for (Quat& q : s.reference) q = q * trim->board_to_vehicle;
    if (!any_reference)
        s.reference.clear();
    else
        s.setMetadata("reference", "the autopilot's ATTITUDE messages");
    const double t0 = s.samples.front().t_s;
    for (ImuSample& smp : s.samples) smp.t_s -= t0;
    if (report) {
        const auto& st = decoder->stats();
        report->notes.push_back("MAVLink: " + std::to_string(st.frames_accepted) + " frames, " +
                                std::to_string(st.rejected()) + " rejected, " +
                                std::to_string(st.samples_lost) +
                                " samples lost by the IMU's clock");
        if (const std::string d = decoder->describe(); !d.empty())
            report->notes.push_back("MAVLink source: " + d);
        if (trim) report->notes.push_back(trim->note);
    }
    return s;
}

}  // namespace imuwb::flightlog
