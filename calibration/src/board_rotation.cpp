// SPDX-License-Identifier: GPL-3.0-or-later
#include "imuwb/calib/board_rotation.h"

#include <array>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <stdexcept>

namespace imuwb::calib {

namespace {

struct NamedRotation {
    double roll_deg, pitch_deg, yaw_deg;
};

// Entries 0..40 of both tables (the same in PX4 and ArduPilot).
constexpr std::array<NamedRotation, 41> kCommon = {{
    {0, 0, 0},     {0, 0, 45},    {0, 0, 90},    {0, 0, 135},   {0, 0, 180},   {0, 0, 225},
    {0, 0, 270},   {0, 0, 315},   {180, 0, 0},   {180, 0, 45},  {180, 0, 90},  {180, 0, 135},
    {0, 180, 0},   {180, 0, 225}, {180, 0, 270}, {180, 0, 315}, {90, 0, 0},    {90, 0, 45},
    {90, 0, 90},   {90, 0, 135},  {270, 0, 0},   {270, 0, 45},  {270, 0, 90},  {270, 0, 135},
    {0, 90, 0},    {0, 270, 0},   {0, 180, 90},  {0, 180, 270}, {90, 90, 0},   {180, 90, 0},
    {270, 90, 0},  {90, 180, 0},  {270, 180, 0}, {90, 270, 0},  {180, 270, 0}, {270, 270, 0},
    {90, 180, 90}, {90, 0, 270},  {90, 68, 293}, {0, 315, 0},   {90, 315, 0},
}};
// PX4's entries 41..47.
constexpr std::array<NamedRotation, 7> kPx4Only = {{
    {270, 0, 180},
    {270, 0, 270},
    {0, 90, 180},
    {0, 9, 180},
    {0, 45, 0},
    {270, 0, 225},
    {270, 0, 315},
}};
// ArduPilot's entry 41 (PITCH_7); its 38 is given to 0.1 deg there (68.8, 293.3).
constexpr NamedRotation kArduPilotPitch7 = {0, 7, 0};
constexpr NamedRotation kArduPilot38 = {90, 68.8, 293.3};

Eigen::Matrix3d fromRollPitchYaw(const NamedRotation& r) {
    return (Eigen::AngleAxisd(r.yaw_deg * kRadPerDeg, Vec3::UnitZ()) *
            Eigen::AngleAxisd(r.pitch_deg * kRadPerDeg, Vec3::UnitY()) *
            Eigen::AngleAxisd(r.roll_deg * kRadPerDeg, Vec3::UnitX()))
        .toRotationMatrix();
}

std::string describe(const NamedRotation& r) {
    std::string out;
    auto part = [&](const char* name, double deg) {
        if (deg == 0.0) return;
        char text[32];
        std::snprintf(text, sizeof text, "%s%s %g", out.empty() ? "" : ", ", name, deg);
        out += text;
    };
    part("roll", r.roll_deg);
    part("pitch", r.pitch_deg);
    part("yaw", r.yaw_deg);
    return out.empty() ? "none" : out;
}

[[noreturn]] void refuse(const std::string& spec, const std::string& why) {
    throw std::invalid_argument(
        "board rotation '" + spec + "': " + why +
        " (valid: none, px4:0..47, ardupilot:0..41, rpy:ROLL,PITCH,YAW in -360..360 deg, or "
        "matrix:m00,m01,m02,m10,m11,m12,m20,m21,m22, a rotation)");
}

std::vector<double> numbers(const std::string& spec, const std::string& list) {
    std::vector<double> out;
    std::stringstream in(list);
    std::string item;
    while (std::getline(in, item, ',')) {
        std::size_t used = 0;
        double v = 0.0;
        try {
            v = std::stod(item, &used);
        } catch (const std::exception&) {
            refuse(spec, "'" + item + "' is not a number");
        }
        if (used != item.size() || !std::isfinite(v))
            refuse(spec, "'" + item + "' is not a number");
        out.push_back(v);
    }
    return out;
}

int tableIndex(const std::string& spec, const std::string& text, int max) {
    std::size_t used = 0;
    int n = -1;
    try {
        n = std::stoi(text, &used);
    } catch (const std::exception&) {
        refuse(spec, "'" + text + "' is not a rotation number");
    }
    if (used != text.size() || n < 0 || n > max)
        refuse(spec, "'" + text + "' is outside 0.." + std::to_string(max));
    return n;
}

BoardRotation named(const std::string& spec, const NamedRotation& r) {
    BoardRotation b;
    b.spec = spec;
    b.description = describe(r);
    b.sensor_to_body = fromRollPitchYaw(r);
    return b;
}

}  // namespace

ImuSample BoardRotation::apply(const ImuSample& s) const {
    ImuSample out = s;
    out.acc_mps2 = sensor_to_body * s.acc_mps2;
    out.gyro_radps = sensor_to_body * s.gyro_radps;
    if (s.hasMagnetometerReading()) out.mag_uT = sensor_to_body * s.mag_uT;
    return out;
}

BoardRotation parseBoardRotation(const std::string& spec) {
    if (spec == "none" || spec.empty()) return {};
    const auto colon = spec.find(':');
    if (colon == std::string::npos) refuse(spec, "no table or form before ':'");
    const std::string form = spec.substr(0, colon), rest = spec.substr(colon + 1);
    if (form == "px4") {
        const int n = tableIndex(spec, rest, 47);
        return named(spec, n <= 40 ? kCommon[static_cast<std::size_t>(n)]
                                   : kPx4Only[static_cast<std::size_t>(n - 41)]);
    }
    if (form == "ardupilot") {
        const int n = tableIndex(spec, rest, 41);
        return named(spec, n == 41   ? kArduPilotPitch7
                           : n == 38 ? kArduPilot38
                                     : kCommon[static_cast<std::size_t>(n)]);
    }
    if (form == "rpy") {
        const std::vector<double> v = numbers(spec, rest);
        if (v.size() != 3) refuse(spec, "needs three angles");
        for (double a : v)
            if (std::abs(a) > 360.0) refuse(spec, "an angle is outside -360..360 deg");
        return named(spec, {v[0], v[1], v[2]});
    }
    if (form == "matrix") {
        const std::vector<double> v = numbers(spec, rest);
        if (v.size() != 9) refuse(spec, "needs nine entries");
        BoardRotation b;
        b.spec = spec;
        b.description = "custom matrix";
        b.sensor_to_body = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(v.data());
        const double orthonormality =
            (b.sensor_to_body * b.sensor_to_body.transpose() - Eigen::Matrix3d::Identity())
                .cwiseAbs()
                .maxCoeff();
        if (orthonormality > 1e-6) refuse(spec, "the matrix is not orthonormal");
        if (b.sensor_to_body.determinant() < 0.0)
            refuse(spec, "the matrix is a reflection (determinant -1), not a rotation");
        return b;
    }
    refuse(spec, "unknown form '" + form + "'");
}

std::string matrixSpec(const Eigen::Matrix3d& m) {
    std::string out = "matrix:";
    char text[32];
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) {
            std::snprintf(text, sizeof text, "%s%.17g", r + c == 0 ? "" : ",", m(r, c));
            out += text;
        }
    return out;
}

std::vector<std::string> namedBoardRotations(const std::string& table) {
    const int last = table == "px4" ? 47 : table == "ardupilot" ? 41 : -1;
    std::vector<std::string> out;
    for (int n = 0; n <= last; ++n) out.push_back(table + ":" + std::to_string(n));
    return out;
}

}  // namespace imuwb::calib
