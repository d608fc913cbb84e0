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

std::vector<std::string> logCorrections(const std::vector<StoredParameter>& stored,
                                        const std::string& sensor) {
    // (name, identity value); "#" stands for each of the axes X, Y, Z.
    using Correction = std::pair<std::string, double>;
    std::vector<Correction> names;
    if (sensor == "magnetometer")
        names = {{"CAL_MAG0_#OFF", 0.0}, {"CAL_MAG0_#SCALE", 1.0}, {"CAL_MAG0_#ODIAG", 0.0},
                 {"COMPASS_OFS_#", 0.0}, {"COMPASS_DIA_#", 1.0},   {"COMPASS_ODI_#", 0.0},
                 {"COMPASS_SCALE", 1.0}, {"COMPASS_MOTCT", 0.0},   {"TC_M_ENABLE", 0.0}};
    else if (sensor == "accelerometer")
        names = {{"CAL_ACC0_#OFF", 0.0}, {"CAL_ACC0_#SCALE", 1.0},  {"INS_ACCOFFS_#", 0.0},
                 {"INS_ACCSCAL_#", 1.0}, {"INS_TCAL1_ENABLE", 0.0}, {"TC_A_ENABLE", 0.0}};
    else if (sensor == "gyroscope")
        names = {{"CAL_GYRO0_#OFF", 0.0},
                 {"INS_GYROFFS_#", 0.0},
                 {"INS_TCAL1_ENABLE", 0.0},
                 {"TC_G_ENABLE", 0.0}};
    std::vector<std::string> out;
    const auto check = [&](const std::string& name, double identity) {
        const auto it = std::find_if(stored.begin(), stored.end(),
                                     [&](const StoredParameter& p) { return p.name == name; });
        if (it == stored.end()) return;
        // ArduPilot keeps an unset COMPASS_DIA_* (and COMPASS_SCALE) at 0 and reads it as 1.
        const bool unset_scale =
            identity == 1.0 && it->value == 0.0 && name.rfind("COMPASS_", 0) == 0;
        if (std::abs(it->value - identity) <= 1e-6 || unset_scale) return;
        char text[96];
        std::snprintf(text, sizeof text, "%s=%.6g", name.c_str(), it->value);
        out.push_back(text);
    };
    for (const auto& [pattern, identity] : names) {
        const std::size_t axis = pattern.find('#');
        if (axis == std::string::npos) {
            check(pattern, identity);
            continue;
        }
        for (const char a : {'X', 'Y', 'Z'}) {
            std::string name = pattern;
            name[axis] = a;
            check(name, identity);
        }
    }
    return out;
}

Session tlogSession(const std::vector<std::uint8_t>& bytes, const std::string& name,
                    FlightLogReport* report) {
    auto decoder = protocol::makeDecoder("mavlink");
    protocol::DecodedBatch batch;
    Session s;
    s.setMetadata("source", "MAVLink telemetry log " + name);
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
    }
    return s;
}

}  // namespace imuwb::flightlog
