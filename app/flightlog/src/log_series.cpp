// SPDX-License-Identifier: GPL-3.0-or-later
#include "log_series.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "imuwb/attitude_resampling.h"
#include "imuwb/frames.h"

namespace imuwb::flightlog {

namespace {

// A magnetometer reading more than this older than the IMU sample it would go on belongs to a
// gap in the IMU log [s]: it is dropped rather than put on the wrong sample.
constexpr double kMagLate_s = 0.05;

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

void Series::add(double t, std::vector<double> v) {
    if (!std::isfinite(t)) {
        ++out_of_order;
        return;
    }
    if (!t_s.empty() && t <= t_s.back()) {
        ++out_of_order;
        // (The first sample has no one before it: taken as the odd one out, and a first time
        // wild the other way is dropWildEnds()'s.)
        if (t < t_s.back() && (t_s.size() == 1 || t > t_s[t_s.size() - 2])) {
            t_s.back() = t;
            values.back() = std::move(v);
        }
        return;
    }
    t_s.push_back(t);
    values.push_back(std::move(v));
}

void Series::dropWildEnds() {
    constexpr double kMinWildGap_s = 3600.0, kMinWildSteps = 1000.0;
    if (t_s.size() < 4) return;
    std::vector<double> steps(t_s.size() - 1);
    for (std::size_t k = 0; k + 1 < t_s.size(); ++k) steps[k] = t_s[k + 1] - t_s[k];
    std::nth_element(steps.begin(), steps.begin() + steps.size() / 2, steps.end());
    const double limit = std::max(kMinWildGap_s, kMinWildSteps * steps[steps.size() / 2]);
    if (t_s[t_s.size() - 1] - t_s[t_s.size() - 2] > limit) {
        t_s.pop_back();
        values.pop_back();
        ++out_of_order;
    }
    if (t_s[1] - t_s[0] > limit) {
        t_s.erase(t_s.begin());
        values.erase(values.begin());
        ++out_of_order;
    }
}

std::optional<ArduPilotTrim> ardupilotTrim(
    const std::function<std::optional<double>(const std::string& name)>& parameter) {
    const double x = parameter("AHRS_TRIM_X").value_or(0.0),
                 y = parameter("AHRS_TRIM_Y").value_or(0.0),
                 z = parameter("AHRS_TRIM_Z").value_or(0.0);
    if ((x == 0.0 && y == 0.0 && z == 0.0) || !std::isfinite(x + y + z)) return std::nullopt;
    char note[200];
    std::snprintf(note, sizeof note,
                  "reference: turned from the vehicle's frame into the board's by AHRS_TRIM_X "
                  "%.4f, _Y %.4f, _Z %.4f rad (the IMU reads the board)",
                  x, y, z);
    return ArduPilotTrim{quatFromEuler({x, y, z}), note};
}

void sessionFromSeries(const LogSeries& in, Session& s, FlightLogReport& r) {
    const Series& imu = in.imu;
    const auto& mag = in.mag_uT;
    const auto& temperature = in.temperature_C;
    std::size_t next_mag = 0, next_temperature = 0, not_readings = 0;
    for (std::size_t k = 0; k < imu.t_s.size(); ++k) {
        ImuSample smp;
        smp.t_s = imu.t_s[k];
        const auto& v = imu.values[k];
        smp.gyro_radps = Vec3(v[0], v[1], v[2]);
        smp.acc_mps2 = Vec3(v[3], v[4], v[5]);
        if (mag && in.mag_at_imu_rate) {
            // The same messages as the IMU's: one reading per sample.
            for (int c = 0; c < 3; ++c) smp.mag_uT(c) = mag->values[k][c];
        } else if (mag) {
            // Each reading once, on the first IMU sample at or after it; the samples between
            // readings have none (zero, which every filter takes as "no reading"). Interpolated
            // between readings 0.5 s apart, a turning board's field would be made up, and a
            // disturbed one would look steady.
            while (next_mag < mag->t_s.size() && mag->t_s[next_mag] < smp.t_s - kMagLate_s)
                ++next_mag;  // readings older than one IMU step: the IMU log has a gap there
            if (next_mag < mag->t_s.size() && mag->t_s[next_mag] <= smp.t_s) {
                for (int c = 0; c < 3; ++c) smp.mag_uT(c) = mag->values[next_mag][c];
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
        // reading, and a session file would refuse it. The magnetometer is another message: a
        // bad reading of it is no reading (zero), and the IMU's sample stays.
        if (!(smp.mag_uT.array().abs() <= kMaxAbsMag_uT).all()) smp.mag_uT = Vec3::Zero();
        if (!readingsWithinSensorRanges(smp)) {
            ++not_readings;
            continue;
        }
        s.samples.push_back(smp);
    }
    if (imu.out_of_order > 0)
        r.notes.push_back(std::to_string(imu.out_of_order) +
                          (imu.out_of_order == 1 ? " IMU message" : " IMU messages") +
                          " out of time order dropped (a time stamp not after the one before, or "
                          "far ahead of both its neighbours)");
    if (not_readings > 0)
        r.notes.push_back(std::to_string(not_readings) +
                          " IMU samples dropped: a value not finite or beyond any sensor's range");
    if (in.reference) s.reference = attitudeOnto(*in.reference, s.samples);
    if (in.truth) s.truth = attitudeOnto(*in.truth, s.samples);
    // Autopilots reference their yaw to true north (with the declination they used); the
    // workbench's filters to magnetic north. Turn the log's attitudes into the magnetic frame:
    // q_mag = Rz(-declination) q_true, so that both are scored alike.
    if (in.declination_deg) {
        const double decl_rad = *in.declination_deg * std::numbers::pi / 180.0;
        const Quat to_magnetic(Eigen::AngleAxisd(-decl_rad, Vec3::UnitZ()));
        for (auto* attitudes : {&s.reference, &s.truth})
            for (Quat& q : *attitudes)
                if (!isMissing(q)) q = to_magnetic * q;
        char note[200];
        std::snprintf(note, sizeof note,
                      "reference and truth turned by -%s = %.2f deg about down into the "
                      "magnetic frame of the workbench's filters",
                      in.declination_parameter.c_str(),
                      *in.declination_deg == 0.0 ? 0.0 : -*in.declination_deg);
        r.notes.push_back(note);
        s.setMetadata("declination_deg", std::to_string(*in.declination_deg));
    }
    if (!s.samples.empty()) {
        const double t0 = imu.t_s.front();
        for (ImuSample& smp : s.samples) smp.t_s -= t0;
    }
    std::string notes;
    for (const std::string& n : r.notes) notes += (notes.empty() ? "" : "; ") + n;
    s.setMetadata("import", notes);
    if (!r.problems.empty())
        s.setMetadata("damage", std::to_string(r.problems.size()) +
                                    " damaged places, the first at byte " +
                                    std::to_string(r.problems.front().offset) + ": " +
                                    r.problems.front().what);
}

}  // namespace imuwb::flightlog
