// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// The session data model shared by every part of the workbench. Frames: see frames.h.

#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "imuwb/frames.h"

namespace imuwb {

// One synchronous reading of the three sensors, in the body frame.
struct ImuSample {
    double t_s = 0.0;                // time since the session's start [s]
    Vec3 acc_mps2 = Vec3::Zero();    // specific force [m/s^2]
    Vec3 gyro_radps = Vec3::Zero();  // angular rate [rad/s]: the mean over the interval that
                                     // ends at t_s (what integrating sensor filters report)
    Vec3 mag_uT = Vec3::Zero();      // magnetic field [uT]
    // The IMU's temperature [deg C], -60 .. 150 where a source reports it; NaN where not.
    double temp_C = std::numeric_limits<double>::quiet_NaN();
    bool hasTemperature() const { return std::isfinite(temp_C); }
    // A zero field is no reading: a source whose magnetometer is slower than its IMU (a flight
    // log's, a board's that sends the field every few frames) leaves the samples between zero.
    bool hasMagnetometerReading() const { return mag_uT != Vec3::Zero(); }
};

inline constexpr double kMinTemperature_C = -60.0, kMaxTemperature_C = 150.0;

// The widest readings a sensor gives, with margin; a value beyond is garbage, not a measurement
// (a damaged frame that passed its check, a float's stray exponent): session files refuse it
// with its place, decoders and flight-log imports drop the sample and count it. 400 g (the
// widest MEMS accelerometers: +-400 g), 400 rad/s (the widest MEMS gyros: +-20000 deg/s,
// 349 rad/s), 10 mT (six times the widest magnetometers' +-1.6 mT, for hard iron near a
// magnet). A clock reads within 1e10 s (317 years) of its zero.
inline constexpr double kMaxAbsAcc_mps2 = 4000.0, kMaxAbsGyro_radps = 400.0,
                        kMaxAbsMag_uT = 10000.0, kMaxAbsTime_s = 1e10;

// Every reading of acc, gyro and mag finite and within the ranges above (not the clock).
inline bool readingsWithinSensorRanges(const ImuSample& s) {
    // Element by element, so that a NaN anywhere fails (a comparison with NaN is false). Not
    // maxCoeff(): Eigen's max keeps the earlier value when the later one is NaN, and a NaN in y
    // or z passed (a review of this check).
    return (s.acc_mps2.array().abs() <= kMaxAbsAcc_mps2).all() &&
           (s.gyro_radps.array().abs() <= kMaxAbsGyro_radps).all() &&
           (s.mag_uT.array().abs() <= kMaxAbsMag_uT).all();
}

// Ordered `key: value` metadata (rate, board, frame convention, source, ...).
using SessionMetadata = std::vector<std::pair<std::string, std::string>>;

// A recorded or simulated session. The optional per-sample columns are either empty or have
// exactly samples.size() entries; a missing attitude is isMissing() (see frames.h).
struct Session {
    SessionMetadata metadata;
    std::vector<ImuSample> samples;
    std::vector<Quat> reference;             // reference attitude, body to NED (another sensor)
    std::vector<Quat> truth;                 // true attitude, body to NED (simulated data)
    std::vector<Vec3> true_gyro_bias_radps;  // true gyro bias (simulated data)
    std::vector<std::uint8_t> scored;        // 1 where the sample counts for scoring; empty = all
    // A recording's host arrival time of each sample [s since the link's first bytes], beside
    // t_s (the board's clock): an outage is a gap in both. Empty = not recorded.
    std::vector<double> host_time_s;

    const std::string* findMetadata(const std::string& key) const;
    void setMetadata(const std::string& key, const std::string& value);
};

}  // namespace imuwb
