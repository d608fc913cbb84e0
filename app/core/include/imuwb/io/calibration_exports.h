// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// A calibration profile in the forms other software takes. What a target cannot represent is
// left out and said so in the output (a comment), never silently dropped. The profile's fits
// are in body axes (board_rotation.h); each export is in the axes its target applies it in:
//  - a C99 header for firmware: each sensor's bias in the sensor's axes and the matrix from
//    the sensor's readings to corrected body-axis values (calibration_profile.h times the board
//    rotation), and an inline function that applies them;
//  - an ArduPilot parameter file (Mission Planner's NAME,VALUE lines): COMPASS_OFS_* = -b in
//    milligauss (ArduPilot adds the offsets, then multiplies by the DIA/ODI matrix, AP_Compass
//    correct_field), COMPASS_DIA_* and COMPASS_ODI_* = W (symmetric; the alignment R is not
//    representable), INS_ACCOFFS_* = b in m/s^2 and INS_ACCSCAL_* = K (ArduPilot subtracts, then
//    scales per axis; the misalignment T is not representable); INS_ACC* in the sensor's axes
//    (ArduPilot applies them before AHRS_ORIENTATION, which the file sets to the profile's
//    board rotation), COMPASS_* in the body's (applied after);
//  - with a thermal section: INS_TCAL1_* in the ArduPilot file (the polynomial re-expanded
//    about ArduPilot's fixed 35 deg C, constant dropped, times 1e6), PX4's TC_* parameters,
//    and the polynomials with an evaluating function in the header;
//  - MotionCal's 68-byte calibration packet, in the sensor's axes (motioncal_packet.h).

#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>

#include "imuwb/calib/calibration_profile.h"
#include "imuwb/protocol/motioncal_packet.h"

namespace imuwb::io {

// A profile that lacks what the export needs (e.g. no magnetometer for MotionCal).
class ExportError : public std::runtime_error {
  public:
    using std::runtime_error::runtime_error;
};

std::string firmwareHeader(const calib::CalibrationProfile& profile, const std::string& name);
// The first line of an export whose profile failed its quality gates (`failed`: their text,
// calibration_json.h failedGates), as a C comment or a parameter file's "#" comment; "" when
// nothing failed.
std::string failedGateNote(const std::string& failed, bool c_comment);
std::string ardupilotParameters(const calib::CalibrationProfile& profile, const std::string& name);
// PX4's parameters (a .params file of QGroundControl's "1 1 NAME VALUE TYPE" lines) of
// instance 0, in the sensor's axes: CAL_MAG0_* (gauss), CAL_ACC0_* (m/s^2), CAL_GYRO0_* (rad/s)
// and SENS_BOARD_ROT (or its level adjustment) from the sensor sections, TC_G0_* / TC_A0_* from
// the thermal one; what PX4 cannot hold (misalignment, a gyro scale) is said in a comment.
// ExportError for a profile with none of them.
std::string px4Parameters(const calib::CalibrationProfile& profile, const std::string& name);

// MotionCal's packet (motioncal_packet.h) of the profile's magnetometer, in the sensor's axes.
std::array<std::uint8_t, protocol::kMotionCalPacketBytes> motionCalPacket(
    const calib::CalibrationProfile& profile);

}  // namespace imuwb::io
