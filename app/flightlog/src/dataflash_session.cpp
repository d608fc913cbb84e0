// SPDX-License-Identifier: GPL-3.0-or-later
// An ArduPilot DataFlash log as a session (flight_log_session.h).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <map>
#include <numbers>
#include <optional>

#include "imuwb/flightlog/flight_log_session.h"
#include "log_series.h"

namespace imuwb::flightlog {

namespace {

constexpr double kUtPerGauss = 100.0;

// A quantity's columns in the session's unit. ArduPilot documents the unit and multiplier it
// logs (AP_InertialSensor: IMU.GyrX rad/s, AccX m/s/s; AP_Compass: MAG.MagX Gauss x 1e-3, i.e.
// milligauss); a log that states its own (FMTU) is read by them, and one it states that
// `per_unit` does not hold is refused.
struct Quantity {
    std::string unit;                        // ArduPilot's
    double multiplier = 1.0;                 // ArduPilot's
    std::map<std::string, double> per_unit;  // the session's unit in one of each unit taken
};

const Quantity kRate{"rad/s", 1.0, {{"rad/s", 1.0}, {"deg/s", std::numbers::pi / 180.0}}};
const Quantity kAcceleration{"m/s/s", 1.0, {{"m/s/s", 1.0}, {"m/s^2", 1.0}}};
const Quantity kField{"Gauss", 1e-3, {{"Gauss", kUtPerGauss}, {"mGauss", 1e-3 * kUtPerGauss}}};

// `column`'s factor into the session's unit in messages of `f`. Where the log's statement
// differs from ArduPilot's, `notes` gets it once.
double columnFactor(const DataflashLog& log, const DataflashFormat& f, const std::string& column,
                    const Quantity& q, std::vector<std::string>& notes) {
    const DataflashLog::ColumnUnit stated = log.columnUnit(f, column);
    const std::string unit = stated.unit.empty() ? q.unit : stated.unit;
    // ArduPilot's multiplier goes with its unit: another's, stated without one, is as stored.
    const double multiplier = stated.multiplier.value_or(unit == q.unit ? q.multiplier : 1.0);
    const auto per = q.per_unit.find(unit);
    if (per == q.per_unit.end()) {
        std::string taken;
        for (const auto& [u, _] : q.per_unit) taken += (taken.empty() ? "" : ", ") + u;
        throw DataflashError(
            f.name + "." + column + " is in " + unit +
            " (the log's FMTU and UNIT), which is not one this reader takes: " + taken);
    }
    if (unit != q.unit || multiplier != q.multiplier) {
        // Once for a message's columns alike (MagX..MagZ).
        char in[120];
        std::snprintf(in, sizeof in, " in %s x %g (the log's FMTU)", unit.c_str(), multiplier);
        const bool said = std::any_of(notes.begin(), notes.end(), [&](const std::string& n) {
            return n.rfind(f.name + ".", 0) == 0 && n.find(in) != std::string::npos;
        });
        char ardupilot[80];
        std::snprintf(ardupilot, sizeof ardupilot, ", not ArduPilot's %s x %g", q.unit.c_str(),
                      q.multiplier);
        if (!said) notes.push_back(f.name + "." + column + in + ardupilot);
    }
    return per->second * multiplier;
}

// The messages of one sensor instance: those whose instance column (`I` for a sensor, `C` for
// an EKF core) is 0, or all of them where the message has no such column (logs before
// ArduPilot 4.0: IMU, IMU2, IMU3).
struct Instance {
    std::vector<const DataflashLog::Message*> messages;
    std::map<int, std::size_t> seen;  // instance -> messages, of every instance in the log
};

Instance firstInstance(const DataflashLog& log, const std::string& name,
                       const std::string& column = "I") {
    Instance out;
    const auto it = log.messages.find(name);
    if (it == log.messages.end()) return out;
    std::optional<std::size_t> format;
    std::optional<DataflashFieldRef> instance;
    for (const DataflashLog::Message& m : it->second) {
        if (m.format != format) {
            format = m.format;
            instance = DataflashLog::field(log.format(m), column);
        }
        const double v = instance ? log.value(m, *instance) : 0.0;
        if (!(v >= 0.0 && v < 256.0)) continue;  // no instance number (a crafted FMT's float)
        const int i = static_cast<int>(v);
        ++out.seen[i];
        if (i == 0) out.messages.push_back(&m);
    }
    return out;
}

std::string instanceList(const Instance& instance) {
    std::string text;
    for (const auto& [i, n] : instance.seen)
        text += (text.empty() ? "" : ", ") + std::to_string(i) + " (" + std::to_string(n) +
                " messages)";
    return text;
}

// Each column's factor in messages of a format (columnFactor), or 1.
using ColumnFactors = std::function<double(const DataflashFormat&, const std::string& column)>;

// The columns' values of each message, with its time (TimeUS, or TimeMS in older logs). A
// message whose format lacks one of them (the type was defined again without it) is skipped
// and counted; nullopt when no message has them all.
std::optional<Series> readSeries(const DataflashLog& log, const Instance& instance,
                                 const std::vector<std::string>& columns,
                                 const ColumnFactors& factor = {}, std::size_t* skipped = nullptr) {
    struct Refs {
        std::optional<DataflashFieldRef> time;  // in seconds
        std::vector<DataflashFieldRef> values;  // empty: a column is missing
        std::vector<double> factors;
    };
    std::map<std::size_t, Refs> by_format;  // field references, once per format
    Series out;
    for (const DataflashLog::Message* m : instance.messages) {
        auto [it, fresh] = by_format.try_emplace(m->format);
        Refs& refs = it->second;
        if (fresh) {
            const DataflashFormat& f = log.format(*m);
            refs.time = DataflashLog::timeField(f);
            for (const std::string& c : columns) {
                const auto ref = DataflashLog::field(f, c);
                if (!ref) {
                    refs.values.clear();
                    break;
                }
                refs.values.push_back(*ref);
                refs.factors.push_back(factor ? factor(f, c) : 1.0);
            }
        }
        if (!refs.time || refs.values.size() != columns.size()) {
            if (skipped) ++*skipped;
            continue;
        }
        std::vector<double> v;
        v.reserve(refs.values.size());
        for (std::size_t i = 0; i < refs.values.size(); ++i)
            v.push_back(refs.factors[i] * log.value(*m, refs.values[i]));
        out.add(log.value(*m, *refs.time), std::move(v));
    }
    if (out.t_s.empty()) return std::nullopt;
    return out;
}

// The declination EKF3 (XKF2) or EKF2 (NKF2) used, from the heading of its earth field
// estimate (MN, ME: north and east [milligauss]) of core 0, median over the log [deg].
std::optional<double> ekfDeclination_deg(const DataflashLog& log, std::string& source) {
    for (const char* name : {"XKF2", "NKF2"}) {
        const auto field = readSeries(log, firstInstance(log, name, "C"), {"MN", "ME"});
        if (!field) continue;
        std::vector<double> declination;
        for (const auto& v : field->values)
            if (std::hypot(v[0], v[1]) > 1.0) declination.push_back(std::atan2(v[1], v[0]));
        if (declination.empty()) continue;
        std::nth_element(declination.begin(), declination.begin() + declination.size() / 2,
                         declination.end());
        source = std::string(name) + " (atan2(ME, MN), the median)";
        return declination[declination.size() / 2] * 180.0 / std::numbers::pi;
    }
    return std::nullopt;
}

// ATT's Roll, Pitch, Yaw [deg] (ArduPilot's attitude, body FRD to NED, Z-Y-X) as quaternions.
std::optional<Series> attitudeSeries(const DataflashLog& log) {
    auto euler = readSeries(
        log, firstInstance(log, "ATT"), {"Roll", "Pitch", "Yaw"},
        [](const DataflashFormat&, const std::string&) { return std::numbers::pi / 180.0; });
    if (!euler) return std::nullopt;
    for (std::vector<double>& v : euler->values) {
        const Quat q = quatFromEuler({v[0], v[1], v[2]});
        v = {q.w(), q.x(), q.y(), q.z()};
    }
    return euler;
}

// A level calibration in the log's time changes AHRS_TRIM: the ATT before it was the old
// trim's. Only the last value is applied; this says so, naming the parameters that changed.
std::string trimChangedDuringTheLog(const DataflashLog& log) {
    const auto parm = log.messages.find("PARM");
    if (parm == log.messages.end()) return {};
    std::map<std::string, std::vector<double>> values;
    for (const DataflashLog::Message& m : parm->second) {
        const std::string name = log.text(m, "Name");
        const auto value = DataflashLog::field(log.format(m), "Value");
        if (!value || name.rfind("AHRS_TRIM_", 0) != 0) continue;
        std::vector<double>& seen = values[name];
        const double v = log.value(m, *value);
        if (std::find(seen.begin(), seen.end(), v) == seen.end()) seen.push_back(v);
    }
    std::string changed;
    for (const auto& [name, seen] : values)
        if (seen.size() > 1) changed += (changed.empty() ? "" : ", ") + name;
    if (changed.empty()) return {};
    return changed +
           " changed during the log (a level calibration): the last value is applied "
           "to the whole reference, and the part before the change is off by the "
           "difference";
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
    // The calibration's own parameters, not their neighbours (INS_ACCEL_FILTER, INS_GYRO_RATE).
    const auto calibration = [](const std::string& name) {
        for (const char* prefix :
             {"INS_ACCOFFS",  "INS_ACCSCAL",     "INS_ACC2OFFS",     "INS_ACC2SCAL",
              "INS_ACC3OFFS", "INS_ACC3SCAL",    "INS_GYROFFS",      "INS_GYR2OFFS",
              "INS_GYR3OFFS", "INS_TCAL",        "COMPASS_OFS",      "COMPASS_DIA",
              "COMPASS_ODI",  "COMPASS_SCALE",   "COMPASS_ORIENT",   "COMPASS_MOT",
              "COMPASS_DEC",  "COMPASS_AUTODEC", "AHRS_ORIENTATION", "AHRS_TRIM"})
            if (name.rfind(prefix, 0) == 0) return true;
        // INS_ACC1_CALTEMP, INS_GYR2_CALTEMP: the temperature the offsets were taken at.
        return (name.rfind("INS_ACC", 0) == 0 || name.rfind("INS_GYR", 0) == 0) &&
               name.size() > 8 && name.ends_with("_CALTEMP");
    };
    std::vector<StoredParameter> out;
    for (const auto& [name, value] : log.parameters)
        if (calibration(name)) out.push_back({name, value, false});
    return out;
}

Session dataflashSession(const DataflashLog& log, FlightLogReport* report) {
    FlightLogReport local;
    FlightLogReport& r = report ? *report : local;
    r.problems = log.problems;
    LogSeries in;
    const Instance imu = firstInstance(log, "IMU");
    std::size_t skipped = 0;
    std::vector<std::string> unit_notes;
    auto imu_series = readSeries(
        log, imu, {"GyrX", "GyrY", "GyrZ", "AccX", "AccY", "AccZ"},
        [&](const DataflashFormat& f, const std::string& column) {
            return columnFactor(log, f, column, column[0] == 'G' ? kRate : kAcceleration,
                                unit_notes);
        },
        &skipped);
    if (!imu_series) {
        if (!imu.seen.empty() && imu.messages.empty())
            throw DataflashError("no IMU message of instance 0 in the log; it has instances " +
                                 instanceList(imu));
        throw DataflashError("no IMU message with TimeUS, GyrX..GyrZ and AccX..AccZ in the log" +
                             std::string(log.messages.count("GYR") ? " (only the raw GYR/ACC "
                                                                     "messages, not read: set "
                                                                     "LOG_BITMASK's IMU bit)"
                                                                   : ""));
    }
    in.imu = std::move(*imu_series);
    in.imu.dropWildEnds();
    {
        const double span = in.imu.t_s.back() - in.imu.t_s.front();
        char note[240];
        std::snprintf(note, sizeof note, "IMU: instance 0 of %zu, %zu samples (%.0f Hz)%s",
                      imu.seen.size(), in.imu.t_s.size(),
                      span > 0.0 ? static_cast<double>(in.imu.t_s.size() - 1) / span : 0.0,
                      skipped > 0 ? (", " + std::to_string(skipped) +
                                     " of another layout without those columns skipped")
                                        .c_str()
                                  : "");
        r.notes.push_back(note);
    }
    const Instance mag = firstInstance(log, "MAG");
    std::string mag_refused;
    try {
        in.mag_uT = readSeries(log, mag, {"MagX", "MagY", "MagZ"},
                               [&](const DataflashFormat& f, const std::string& column) {
                                   return columnFactor(log, f, column, kField, unit_notes);
                               });
    } catch (const DataflashError& e) {
        mag_refused = e.what();  // the gyro and the accelerometer are still of use
    }
    if (in.mag_uT) {
        char note[200];
        std::snprintf(note, sizeof note,
                      "magnetometer: MAG instance 0 of %zu, %zu readings, each on "
                      "the first IMU sample at or after it (zero between readings)",
                      mag.seen.size(), in.mag_uT->t_s.size());
        r.notes.push_back(note);
    } else if (!mag_refused.empty()) {
        r.notes.push_back("no magnetometer read: " + mag_refused + "; mag is zero");
    } else {
        r.notes.push_back("no magnetometer in the log: mag is zero");
    }
    r.notes.insert(r.notes.end(), unit_notes.begin(), unit_notes.end());
    // "T" since ArduPilot 4.0, "Temp" before.
    for (const char* column : {"T", "Temp"})
        if (!in.temperature_C && (in.temperature_C = readSeries(log, imu, {column})))
            r.notes.push_back(std::string("temperature: IMU.") + column +
                              ", held from each sample to the next");
    Session s;
    s.setMetadata("source", "ArduPilot DataFlash log");
    if (const std::string v = vehicleLine(log); !v.empty()) s.setMetadata("board", v);
    if ((in.reference = attitudeSeries(log))) {
        r.notes.push_back(
            "reference: ATT Roll, Pitch, Yaw (ArduPilot's estimate), slerped onto "
            "the IMU times");
        s.setMetadata("reference", "ArduPilot's attitude (ATT)");
        const auto trim = ardupilotTrim([&](const std::string& name) {
            const auto it = log.parameters.find(name);
            return it == log.parameters.end() ? std::nullopt : std::optional(it->second);
        });
        if (trim) {
            for (std::vector<double>& v : in.reference->values) {
                const Quat q = Quat(v[0], v[1], v[2], v[3]) * trim->board_to_vehicle;
                v = {q.w(), q.x(), q.y(), q.z()};
            }
            r.notes.push_back(trim->note);
            if (const std::string changed = trimChangedDuringTheLog(log); !changed.empty())
                r.notes.push_back(changed);
        }
    }
    // The declination ArduPilot referred its yaw to true north with. With COMPASS_AUTODEC (the
    // default) it is set from the world magnetic model at the first GPS fix and not saved, so
    // the logged COMPASS_DEC (radians) may be the stale stored one: the EKF's own earth field
    // says which it used.
    const auto autodec = log.parameters.find("COMPASS_AUTODEC");
    const auto dec = log.parameters.find("COMPASS_DEC");
    std::string ekf_source;
    const bool automatic = autodec == log.parameters.end() || autodec->second != 0.0;
    if (const auto from_ekf = automatic ? ekfDeclination_deg(log, ekf_source) : std::nullopt) {
        in.declination_deg = *from_ekf;
        in.declination_parameter = "the EKF's declination from " + ekf_source;
    } else if (dec != log.parameters.end()) {
        in.declination_deg = dec->second * 180.0 / std::numbers::pi;
        in.declination_parameter = "COMPASS_DEC";
        if (automatic && autodec != log.parameters.end())
            r.notes.push_back(
                "COMPASS_AUTODEC is on and the log has no EKF earth field (XKF2, "
                "NKF2): COMPASS_DEC may not be the declination the flight used, "
                "and the reference's heading may be off by the difference");
    }
    sessionFromSeries(in, s, r);
    if (s.samples.empty()) throw DataflashError("the IMU messages hold no finite sample");
    recordLoggedCorrections(s, calibrationParameters(log));
    return s;
}

}  // namespace imuwb::flightlog
