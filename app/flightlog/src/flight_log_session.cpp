// SPDX-License-Identifier: GPL-3.0-or-later
#include "imuwb/flightlog/flight_log_session.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "imuwb/attitude_resampling.h"
#include "imuwb/protocol/decoder.h"

namespace imuwb::flightlog {

namespace {

// A magnetometer reading more than this older than the IMU sample it would go on belongs to a
// gap in the IMU log [s]: it is dropped rather than put on the wrong sample.
constexpr double kMagLate_s = 0.05;

// One topic's samples of a few fields, in time order.
struct Series {
    std::vector<double> t_s;
    std::vector<std::vector<double>> values;  // per sample
};

std::optional<Series> readSeries(const UlogLog& log, const std::string& topic,
                                 const std::vector<std::string>& fields) {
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
        const double t = static_cast<double>(log.timestamp(p)) * 1e-6;
        if (!out.t_s.empty() && t <= out.t_s.back()) continue;  // out of order: keep it monotonic
        std::vector<double> v;
        for (const UlogFieldRef& r : refs) v.push_back(log.value(p, r));
        out.t_s.push_back(t);
        out.values.push_back(std::move(v));
    }
    return out;
}

std::vector<std::string> indexed(const std::string& name, int n) {
    std::vector<std::string> out;
    for (int i = 0; i < n; ++i) out.push_back(name + "[" + std::to_string(i) + "]");
    return out;
}

std::vector<Quat> attitudeOnto(const Series& q, const std::vector<ImuSample>& samples) {
    std::vector<Quat> attitudes;
    attitudes.reserve(q.values.size());
    for (const auto& v : q.values) attitudes.emplace_back(v[0], v[1], v[2], v[3]);
    std::vector<double> at;
    at.reserve(samples.size());
    for (const ImuSample& s : samples) at.push_back(s.t_s);
    return resampleAttitudes(q.t_s, attitudes, at);
}

}  // namespace

Session ulogSession(const UlogLog& log, FlightLogReport* report) {
    FlightLogReport local;
    FlightLogReport& r = report ? *report : local;
    r.problems = log.problems;
    const auto imu = readSeries(log, "sensor_combined", [] {
        auto f = indexed("gyro_rad", 3);
        const auto a = indexed("accelerometer_m_s2", 3);
        f.insert(f.end(), a.begin(), a.end());
        return f;
    }());
    if (!imu) throw UlogError("no sensor_combined data (gyro_rad, accelerometer_m_s2) in the log");
    std::optional<Series> mag =
        readSeries(log, "vehicle_magnetometer", indexed("magnetometer_ga", 3));
    bool mag_at_imu_rate = false;
    if (mag) {
        char note[200];
        std::snprintf(note, sizeof note,
                      "magnetometer: vehicle_magnetometer.magnetometer_ga, %zu readings, each on "
                      "the first sensor_combined sample at or after it (zero between readings)",
                      mag->t_s.size());
        r.notes.push_back(note);
    } else if ((mag = readSeries(log, "sensor_combined", indexed("magnetometer_ga", 3)))) {
        mag_at_imu_rate = true;
        r.notes.push_back("magnetometer: sensor_combined.magnetometer_ga (an older log)");
    } else {
        r.notes.push_back("no magnetometer in the log: mag is zero");
    }
    // The IMU's temperature (issue 13): sensor_gyro's, else sensor_accel's, held from each
    // reading to the next (it changes over seconds; the topics come at the sensor's own rate).
    std::optional<Series> temperature = readSeries(log, "sensor_gyro", {"temperature"});
    const char* temperature_topic = "sensor_gyro";
    if (!temperature) {
        temperature = readSeries(log, "sensor_accel", {"temperature"});
        temperature_topic = "sensor_accel";
    }
    if (temperature)
        r.notes.push_back(std::string("temperature: ") + temperature_topic +
                          ".temperature, held from each reading to the next");
    std::size_t next_temperature = 0;
    Session s;
    s.setMetadata("source", "PX4 ULog");
    if (const auto it = log.info.find("sys_name"); it != log.info.end())
        s.setMetadata("board",
                      it->second + (log.info.count("ver_hw") ? " " + log.info.at("ver_hw") : ""));
    const double t0 = imu->t_s.front();
    std::size_t next_mag = 0, not_readings = 0;
    for (std::size_t k = 0; k < imu->t_s.size(); ++k) {
        ImuSample smp;
        smp.t_s = imu->t_s[k];
        const auto& v = imu->values[k];
        smp.gyro_radps = Vec3(v[0], v[1], v[2]);
        smp.acc_mps2 = Vec3(v[3], v[4], v[5]);
        if (mag && mag_at_imu_rate) {
            // The same messages as the IMU's: one reading per sample.
            for (int c = 0; c < 3; ++c) smp.mag_uT(c) = 100.0 * mag->values[k][c];
        } else if (mag) {
            // Each reading once, on the first IMU sample at or after it; the samples between
            // readings have none (zero, which every filter takes as "no reading"). Interpolated
            // between readings 0.5 s apart, a turning board's field would be made up, and a
            // disturbed one would look steady.
            while (next_mag < mag->t_s.size() && mag->t_s[next_mag] < smp.t_s - kMagLate_s)
                ++next_mag;  // readings older than one IMU step: the IMU log has a gap there
            if (next_mag < mag->t_s.size() && mag->t_s[next_mag] <= smp.t_s) {
                for (int c = 0; c < 3; ++c) smp.mag_uT(c) = 100.0 * mag->values[next_mag][c];
                ++next_mag;
            }
        }
        if (temperature) {
            while (next_temperature + 1 < temperature->t_s.size() &&
                   temperature->t_s[next_temperature + 1] <= smp.t_s)
                ++next_temperature;
            const double t_C = temperature->values[next_temperature][0];
            if (temperature->t_s[next_temperature] <= smp.t_s && t_C >= kMinTemperature_C &&
                t_C <= kMaxTemperature_C)
                smp.temp_C = t_C;
        }
        // A NaN (a sensor timeout) or a value beyond any sensor's range (imu_sample.h) is not a
        // reading, and a session file would refuse it. The magnetometer is another topic: a bad
        // reading of it is no reading (zero), and the IMU's sample stays.
        if (!(smp.mag_uT.array().abs() <= kMaxAbsMag_uT).all()) smp.mag_uT = Vec3::Zero();
        if (!readingsWithinSensorRanges(smp)) {
            ++not_readings;
            continue;
        }
        s.samples.push_back(smp);
    }
    if (not_readings > 0)
        r.notes.push_back(std::to_string(not_readings) +
                          " IMU samples dropped: a value not finite or beyond any sensor's range");
    if (const auto att = readSeries(log, "vehicle_attitude", indexed("q", 4))) {
        s.reference = attitudeOnto(*att, s.samples);
        r.notes.push_back("reference: vehicle_attitude.q (PX4's EKF2), slerped onto the IMU times");
        s.setMetadata("reference", "PX4's EKF2 (vehicle_attitude)");
    }
    if (const auto truth = readSeries(log, "vehicle_attitude_groundtruth", indexed("q", 4))) {
        s.truth = attitudeOnto(*truth, s.samples);
        r.notes.push_back("truth: vehicle_attitude_groundtruth.q, slerped onto the IMU times");
        s.setMetadata("truth", "the simulator's ground truth (vehicle_attitude_groundtruth)");
    }
    // PX4 references its yaw to true north (EKF2_MAG_DECL, the declination it used); the
    // workbench's filters to magnetic north. Turn the log's attitudes into the magnetic frame:
    // q_mag = Rz(-declination) q_true, so that both are scored alike.
    if (const auto it = log.parameters.find("EKF2_MAG_DECL"); it != log.parameters.end()) {
        const double decl_rad = it->second * 3.14159265358979323846 / 180.0;
        const Quat to_magnetic(Eigen::AngleAxisd(-decl_rad, Vec3::UnitZ()));
        for (auto* attitudes : {&s.reference, &s.truth})
            for (Quat& q : *attitudes)
                if (!isMissing(q)) q = to_magnetic * q;
        char note[160];
        std::snprintf(note, sizeof note,
                      "reference and truth turned by -EKF2_MAG_DECL = %.2f deg about down into "
                      "the magnetic frame of the workbench's filters",
                      -it->second);
        r.notes.push_back(note);
        s.setMetadata("declination_deg", std::to_string(it->second));
    }
    for (ImuSample& smp : s.samples) smp.t_s -= t0;
    if (s.samples.empty()) throw UlogError("sensor_combined has no finite sample");
    std::string notes;
    for (const std::string& n : r.notes) notes += (notes.empty() ? "" : "; ") + n;
    s.setMetadata("import", notes);
    if (!log.problems.empty())
        s.setMetadata("damage", std::to_string(log.problems.size()) +
                                    " damaged places, the first at byte " +
                                    std::to_string(log.problems.front().offset) + ": " +
                                    log.problems.front().what);
    return s;
}

std::vector<StoredParameter> calibrationParameters(const UlogLog& log) {
    std::vector<StoredParameter> out;
    for (const auto& [name, value] : log.parameters)
        if (name.rfind("CAL_MAG", 0) == 0 || name.rfind("CAL_ACC", 0) == 0 ||
            name.rfind("CAL_GYRO", 0) == 0 || name.rfind("SENS_BOARD_", 0) == 0)
            out.push_back({name, value, log.integer_parameters.count(name) > 0});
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
