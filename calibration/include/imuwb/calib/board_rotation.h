// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// How the sensor sits on the board: the rotation from the sensor's axes to the body's (frames.h),
//   v_body = R v_sensor,   R = Rz(yaw) Ry(pitch) Rx(roll)
// for the flight controllers' named rotations (PX4's SENS_BOARD_ROT, src/lib/conversion/
// rotation.h, "maps from board attitude to airframe attitude"; ArduPilot's AHRS_ORIENTATION,
// libraries/AP_Math/rotations.h; the two lists agree up to 40, and ArduPilot's equals
// MAVLink's MAV_SENSOR_ORIENTATION), or a custom matrix. Applied to every sample at the
// decoder's output, before calibration: the profile's fits are in body axes, and the profile
// records the rotation they were made under.

#include <string>
#include <vector>

#include "imuwb/imu_sample.h"

namespace imuwb::calib {

struct BoardRotation {
    // "none", "px4:N" and "ardupilot:N" (the tables' numbers), "rpy:ROLL,PITCH,YAW" [deg], or
    // "matrix:..." for a custom one: parseBoardRotation() takes it back.
    std::string spec = "none";
    std::string description = "none";  // the table's name, e.g. "roll 180, yaw 90"
    Eigen::Matrix3d sensor_to_body = Eigen::Matrix3d::Identity();

    bool isIdentity() const { return sensor_to_body.isApprox(Eigen::Matrix3d::Identity(), 1e-12); }
    // The three vectors rotated; a zero magnetometer (no reading) stays zero.
    ImuSample apply(const ImuSample& sensor) const;
};

// Valid specs: "none"; "px4:N" with N in 0..47; "ardupilot:N" with N in 0..41; "rpy:R,P,Y" with
// each angle in -360..360 deg; "matrix:m00,m01,m02,m10,m11,m12,m20,m21,m22" (row-major), a
// rotation (orthonormal within 1e-6, determinant +1). Anything else throws
// std::invalid_argument naming the spec and the valid forms.
BoardRotation parseBoardRotation(const std::string& spec);
// The matrix as a "matrix:" spec (17 significant digits), which parses back to it.
std::string matrixSpec(const Eigen::Matrix3d& sensor_to_body);
// The named rotations of one table ("px4" or "ardupilot"), as specs, in order.
std::vector<std::string> namedBoardRotations(const std::string& table);

}  // namespace imuwb::calib
