// SPDX-License-Identifier: GPL-3.0-or-later
// An ArduPilot DataFlash log as a session (flight_log_session.h).
#include <cstdio>
#include <numbers>

#include "imuwb/flightlog/flight_log_session.h"
#include "log_series.h"

namespace imuwb::flightlog {

namespace {

// ArduPilot logs the field in milligauss (AP_Compass: MAG.MagX, unit G, multiplier 1e-3).
constexpr double kUtPerMilligauss = 0.1;

// The messages of one sensor instance: those with instance column "I" equal to 0, or all of
// them where the message has no instance column (logs before ArduPilot 4.0: IMU, IMU2, IMU3).
struct Instance {
    std::vector<const DataflashLog::Message*> messages;
    std::size_t instances = 0;  // seen in the log
};

Instance firstInstance(const DataflashLog& log, const std::string& name) {
    Instance out;
    const auto it = log.messages.find(name);
    if (it == log.messages.end()) return out;
    std::vector<bool> seen(256, false);
    for (const DataflashLog::Message& m : it->second) {
        const auto instance = DataflashLog::field(log.format(m), "I");
        const int i = instance ? static_cast<int>(log.value(m, *instance)) : 0;
        if (i >= 0 && i < 256 && !seen[static_cast<std::size_t>(i)]) {
            seen[static_cast<std::size_t>(i)] = true;
            ++out.instances;
        }
        if (i == 0) out.messages.push_back(&m);
    }
    return out;
}

// The columns' values of each message, with its time (TimeUS, or TimeMS in older logs);
// nullopt when a message lacks one of them (a format that differs is another message).
std::optional<Series> readSeries(const DataflashLog& log, const Instance& instance,
                                 const std::vector<std::string>& columns, double scale = 1.0) {
    Series out;
    for (const DataflashLog::Message* m : instance.messages) {
        const DataflashFormat& f = log.format(*m);
        double time_scale = 1e-6;
        auto time = DataflashLog::field(f, "TimeUS");
        if (!time) {
            time = DataflashLog::field(f, "TimeMS");
            time_scale = 1e-3;
        }
        if (!time) return std::nullopt;
        std::vector<double> v;
        for (const std::string& c : columns) {
            const auto ref = DataflashLog::field(f, c);
            if (!ref) return std::nullopt;
            v.push_back(scale * log.value(*m, *ref));
        }
        out.add(log.value(*m, *time) * time_scale, std::move(v));
    }
    if (out.t_s.empty()) return std::nullopt;
    return out;
}

// ATT's Roll, Pitch, Yaw [deg] (ArduPilot's attitude, body FRD to NED, Z-Y-X) as quaternions.
std::optional<Series> attitudeSeries(const DataflashLog& log) {
    auto euler = readSeries(log, firstInstance(log, "ATT"), {"Roll", "Pitch", "Yaw"},
                            std::numbers::pi / 180.0);
    if (!euler) return std::nullopt;
    for (std::vector<double>& v : euler->values) {
        const Quat q = quatFromEuler({v[0], v[1], v[2]});
        v = {q.w(), q.x(), q.y(), q.z()};
    }
    return euler;
}

std::string vehicleLine(const DataflashLog& log) {
    for (const std::string& t : log.texts)
        for (const char* firmware : {"ArduCopter", "ArduPlane", "ArduRover", "Rover", "ArduSub",
                                     "AntennaTracker", "Blimp", "APM:"})
            if (t.rfind(firmware, 0) == 0) return t;
    return {};
}

}  // namespace

std::vector<StoredParameter> calibrationParameters(const DataflashLog& log) {
    std::vector<StoredParameter> out;
    for (const auto& [name, value] : log.parameters)
        for (const char* prefix : {"INS_ACC", "INS_GYR", "INS_TCAL", "COMPASS_OFS", "COMPASS_DIA",
                                   "COMPASS_ODI", "COMPASS_SCALE", "COMPASS_ORIENT",
                                   "COMPASS_MOT", "COMPASS_DEC", "AHRS_ORIENTATION", "AHRS_TRIM"})
            if (name.rfind(prefix, 0) == 0) {
                out.push_back({name, value, false});
                break;
            }
    return out;
}

Session dataflashSession(const DataflashLog& log, FlightLogReport* report) {
    FlightLogReport local;
    FlightLogReport& r = report ? *report : local;
    r.problems = log.problems;
    LogSeries in;
    const Instance imu = firstInstance(log, "IMU");
    const auto imu_series =
        readSeries(log, imu, {"GyrX", "GyrY", "GyrZ", "AccX", "AccY", "AccZ"});
    if (!imu_series)
        throw DataflashError("no IMU message with TimeUS, GyrX..GyrZ and AccX..AccZ in the log");
    in.imu = *imu_series;
    {
        const double span = in.imu.t_s.back() - in.imu.t_s.front();
        char note[200];
        std::snprintf(note, sizeof note, "IMU: instance 0 of %zu, %zu samples (%.0f Hz)",
                      imu.instances, in.imu.t_s.size(),
                      span > 0.0 ? static_cast<double>(in.imu.t_s.size() - 1) / span : 0.0);
        r.notes.push_back(note);
    }
    const Instance mag = firstInstance(log, "MAG");
    if ((in.mag_uT = readSeries(log, mag, {"MagX", "MagY", "MagZ"}, kUtPerMilligauss))) {
        char note[200];
        std::snprintf(note, sizeof note,
                      "magnetometer: MAG instance 0 of %zu (milligauss), %zu readings, each on "
                      "the first IMU sample at or after it (zero between readings)",
                      mag.instances, in.mag_uT->t_s.size());
        r.notes.push_back(note);
    } else {
        r.notes.push_back("no magnetometer in the log: mag is zero");
    }
    if ((in.temperature_C = readSeries(log, imu, {"T"})))
        r.notes.push_back("temperature: IMU.T, held from each sample to the next");
    Session s;
    s.setMetadata("source", "ArduPilot DataFlash log");
    if (const std::string v = vehicleLine(log); !v.empty()) s.setMetadata("board", v);
    if ((in.reference = attitudeSeries(log))) {
        r.notes.push_back("reference: ATT Roll, Pitch, Yaw (ArduPilot's estimate), slerped onto "
                          "the IMU times");
        s.setMetadata("reference", "ArduPilot's attitude (ATT)");
    }
    // COMPASS_DEC is in radians.
    if (const auto it = log.parameters.find("COMPASS_DEC"); it != log.parameters.end()) {
        in.declination_deg = it->second * 180.0 / std::numbers::pi;
        in.declination_parameter = "COMPASS_DEC";
    }
    sessionFromSeries(in, s, r);
    if (s.samples.empty()) throw DataflashError("the IMU messages hold no finite sample");
    return s;
}

}  // namespace imuwb::flightlog
