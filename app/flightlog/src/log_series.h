// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// What a flight log's reader takes from it, as time series, and the one way every log becomes a
// session (flight_log_session.h): the IMU's samples, each magnetometer reading once on the first
// sample at or after it, the temperature held from reading to reading, the autopilot's attitude
// slerped onto the samples, and the reference turned from true into magnetic north.

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "imuwb/flightlog/flight_log_session.h"

namespace imuwb::flightlog {

// One message's samples of a few fields, in time order.
struct Series {
    std::vector<double> t_s;
    std::vector<std::vector<double>> values;  // per sample
    std::size_t out_of_order = 0;             // samples dropped by add()
    // A sample not after the last one is dropped: the series stays monotonic. When it is
    // before the last but after the one before that (or the last is the first), the last was
    // the odd one out (a time far ahead: no checksum catches a flipped bit in a timestamp) and
    // this takes its place; otherwise one wild time would drop everything after it.
    void add(double t, std::vector<double> v);
    // add() cannot tell a wild first or last time stamp: either is dropped here when its gap to
    // the next (the one before) is over an hour and a thousand median steps (a flipped high
    // bit of a time in microseconds; no log's dropout is that long), and counted.
    void dropWildEnds();
};

struct LogSeries {
    Series imu;                    // gyro [rad/s] x, y, z, accelerometer [m/s^2] x, y, z
    std::optional<Series> mag_uT;  // x, y, z
    bool mag_at_imu_rate = false;  // one reading per IMU sample, in the IMU's own message
    std::optional<Series> temperature_C;
    std::optional<Series> reference;  // the autopilot's estimate, q = w, x, y, z body to NED
    std::optional<Series> truth;      // a simulator's truth, likewise
    // The declination the autopilot referenced its yaw to true north with [deg], and the name
    // of the parameter it came from.
    std::optional<double> declination_deg;
    std::string declination_parameter;
};

// ArduPilot's attitude (ATT, MAVLink ATTITUDE) is the vehicle's, turned from its board's (the
// IMU's frame, after AHRS_ORIENTATION) by AHRS_TRIM_X/Y/Z [rad], which a level calibration sets:
// R_vehicle_to_ned = R_board_to_ned R_board_to_vehicle^T, R_board_to_vehicle =
// from_euler(x, y, z) (AP_AHRS::update_trim_rotation_matrices; versions before it left z out,
// which is 0 unless set by hand). So the board's attitude is q_vehicle q(x, y, z). Returns
// q(x, y, z) and a note for r.notes from `parameter` (name -> value, none where absent); none
// where the trim is 0 or absent.
struct ArduPilotTrim {
    Quat board_to_vehicle;  // right-multiplies the vehicle's attitude
    std::string note;
};
std::optional<ArduPilotTrim> ardupilotTrim(
    const std::function<std::optional<double>(const std::string& name)>& parameter);

// Fills session's samples, reference and truth and the "import" metadata from the series and
// r.notes (which it appends to). The session is empty when no IMU sample is usable.
void sessionFromSeries(const LogSeries& in, Session& session, FlightLogReport& r);

}  // namespace imuwb::flightlog
