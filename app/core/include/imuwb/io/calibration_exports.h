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
//  - MotionCal's 68-byte calibration packet, in the sensor's axes (../shared/notes/serial-formats.md): bytes 117, 84,
//    16 little-endian float32 (accelerometer and gyro offsets sent as 0, hard iron [uT], field
//    [uT], W diagonal 00 11 22, W off-diagonal 01 02 12), CRC-16/MODBUS of the first 66 bytes,
//    low byte first.

#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>

#include "imuwb/calib/calibration_profile.h"

namespace imuwb::io {

// A profile that lacks what the export needs (e.g. no magnetometer for MotionCal).
class ExportError : public std::runtime_error {
  public:
    using std::runtime_error::runtime_error;
};

std::string firmwareHeader(const calib::CalibrationProfile& profile, const std::string& name);
std::string ardupilotParameters(const calib::CalibrationProfile& profile, const std::string& name);
// PX4's thermal compensation (TC_G*, TC_A* of instance 0, a .params file of QGroundControl's
// "1 1 NAME VALUE TYPE" lines) from the profile's thermal section, in the sensor's axes;
// ExportError without one.
std::string px4Parameters(const calib::CalibrationProfile& profile, const std::string& name);

inline constexpr std::size_t kMotionCalPacketBytes = 68;
std::array<std::uint8_t, kMotionCalPacketBytes> motionCalPacket(
    const calib::CalibrationProfile& profile);

// The magnetometer part of a MotionCal packet or of a board's Cal1:/Cal2: echo.
struct MotionCalValues {
    Vec3 hard_iron_uT = Vec3::Zero();
    double field_uT = 0.0;
    Eigen::Matrix3d soft_iron = Eigen::Matrix3d::Identity();
};
// nullopt unless the 68 bytes carry the signature and a CRC over all of them of 0.
std::optional<MotionCalValues> decodeMotionCalPacket(std::span<const std::uint8_t> packet);
// From the `Cal1:` (ten numbers) and `Cal2:` (nine) lines; nullopt when either is malformed.
std::optional<MotionCalValues> parseMotionCalEcho(const std::string& cal1, const std::string& cal2);
// "" when the echo matches what was sent (hard iron and field within 0.01 uT, the matrix
// within 1e-4: boards print a few decimals), else what differs.
std::string motionCalEchoMismatch(const MotionCalValues& sent, const MotionCalValues& echo);

}  // namespace imuwb::io
