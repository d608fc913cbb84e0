// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Flight logs as sessions (imu_sample.h). PX4 ULog:
//   samples    sensor_combined (instance 0): gyro_rad [rad/s], accelerometer_m_s2 [m/s^2],
//              on its own time base; the magnetometer from vehicle_magnetometer
//              (magnetometer_ga, instance 0) or, in older logs, sensor_combined's
//              magnetometer_ga; gauss -> uT (x 100), linearly interpolated onto the IMU times
//              (held before the first and after the last reading)
//   reference  vehicle_attitude.q (PX4's EKF2), slerped onto the IMU times
//   truth      vehicle_attitude_groundtruth.q when a simulator wrote it, slerped
// Attitudes outside the span of their topic are missing (frames.h). PX4's frames are the
// workbench's: NED, FRD, q = [w x y z] body to earth.
// ArduPilot DataFlash logs (.bin, dataflash.h):
//   samples    IMU instance 0 (the I column; IMU itself in logs without one): GyrX..Z [rad/s],
//              AccX..Z [m/s^2], T [deg C], TimeUS; the magnetometer from MAG instance 0, MagX..Z
//              [milligauss -> uT], each reading on the first IMU sample at or after it
//   reference  ATT Roll, Pitch, Yaw [deg] (ArduPilot's AHRS/EKF), slerped onto the IMU times
// ArduPilot's frames are the workbench's (NED, FRD, Z-Y-X Euler angles); both autopilots
// reference their yaw to true north, so the reference is turned into the magnetic frame by
// the declination they used (EKF2_MAG_DECL [deg], COMPASS_DEC [rad]).
// MAVLink telemetry logs (.tlog: each frame preceded by a u64 big-endian microsecond time):
// through the device link's MAVLink decoder; samples from RAW_IMU/SCALED_IMU/HIGHRES_IMU, the
// reference from ATTITUDE/ATTITUDE_QUATERNION held from the last one.

#include <string>
#include <vector>

#include "imuwb/flightlog/dataflash.h"
#include "imuwb/flightlog/ulog.h"
#include "imuwb/imu_sample.h"
#include "imuwb/protocol/decoder.h"

namespace imuwb::flightlog {

struct FlightLogReport {
    std::vector<std::string> notes;     // what was used, and how
    std::vector<UlogProblem> problems;  // damage found while reading
};

// Throws UlogError when the log has no sensor_combined data.
Session ulogSession(const UlogLog& log, FlightLogReport* report = nullptr);

// The board's stored calibration parameters (CAL_MAG*, CAL_ACC*, CAL_GYRO*, and SENS_BOARD_*:
// the board's rotation and level trims, the frame the calibration holds in), by name, each
// with its type as the log states it (int32_t or float): a device's parameter as a stream
// carries it too.
using StoredParameter = protocol::StreamParameter;
std::vector<StoredParameter> calibrationParameters(const UlogLog& log);
// ArduPilot's: INS_ACC*, INS_GYR*, INS_TCAL* (offsets, scales, temperature calibration),
// COMPASS_OFS*, _DIA*, _ODI*, _SCALE*, _ORIENT*, _MOT*, COMPASS_DEC, AHRS_ORIENTATION and
// AHRS_TRIM_*; a DataFlash log stores every parameter as a float.
std::vector<StoredParameter> calibrationParameters(const DataflashLog& log);

// Throws DataflashError when the log has no IMU message with a usable sample.
Session dataflashSession(const DataflashLog& log, FlightLogReport* report = nullptr);

// The stored calibration that corrects the readings a log holds of one sensor ("magnetometer",
// "accelerometer", "gyroscope"), as "NAME=value" for each parameter that is not the identity
// (an offset not 0, a scale not 1, an off-diagonal not 0, a compensation switched on): PX4's
// CAL_MAG0_* / CAL_ACC0_* / CAL_GYRO0_* and TC_M/A/G_ENABLE, ArduPilot's COMPASS_OFS/DIA/ODI_*,
// COMPASS_SCALE, COMPASS_MOTCT, INS_ACCOFFS/ACCSCAL_*, INS_GYROFFS_*, INS_TCAL1_ENABLE. Both
// autopilots log their sensors corrected (vehicle_magnetometer, sensor_combined; IMU, MAG): a
// fit to such readings is what is left on top of these, not the board's calibration.
std::vector<std::string> logCorrections(const std::vector<StoredParameter>& stored,
                                        const std::string& sensor);

// What corrected a flight log's readings of each sensor goes with its session, so that a fit to
// them is known for a residual wherever the session goes (a converted session file, a replay
// in the GUI's wizard): metadata "<sensor>_logged_corrected_by" (loggedCorrectionsKey) is
// "none" or logCorrections()' "NAME=value" list joined by ", ". The PX4 and ArduPilot sessions
// carry it for the three sensors (a log without the sensor's parameters, cut before its PARM
// messages, says so: not "none"); a telemetry log's says the autopilot's stored calibration,
// which the log does not hold.
std::string loggedCorrectionsKey(const std::string& sensor);
// The list as the metadata, the profile's notes and the refusals say it: joined by ", ".
std::string joinedCorrections(const std::vector<std::string>& parameters);
void recordLoggedCorrections(Session& session, const std::vector<StoredParameter>& stored);
// The parameters that corrected `session`'s readings of `sensor`: empty for readings no stored
// calibration touched (a board's own stream, a log whose parameters are the identity). A
// session converted from a log by an older workbench has a log's "source" and no key: taken
// as corrected, by a calibration the file does not carry.
std::vector<std::string> loggedCorrections(const Session& session, const std::string& sensor);
// The same for a profile's section: a sensor's, or "thermal", whose curves correct the gyro's
// bias and the accelerometer's (both sensors' parameters, each once).
std::vector<std::string> sectionCorrections(const Session& session, const std::string& section);
// The metadata that says a stream's readings of all three sensors were corrected by `by`
// (protocol::Decoder::readingsCorrectedBy: an autopilot's live stream); none for an empty `by`.
SessionMetadata streamCorrections(const std::string& by);
// Adds `from`'s parameters that `into` does not hold yet, in order.
void mergeCorrections(std::vector<std::string>& into, const std::vector<std::string>& from);

// Throws UlogError for a file with no IMU message.
Session tlogSession(const std::vector<std::uint8_t>& bytes, const std::string& name,
                    FlightLogReport* report = nullptr);

}  // namespace imuwb::flightlog
