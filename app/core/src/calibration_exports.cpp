// SPDX-License-Identifier: GPL-3.0-or-later
#include "imuwb/io/calibration_exports.h"

#include <algorithm>
#include <bit>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <sstream>

namespace imuwb::io {

namespace {

// Nine significant digits: a float survives the round trip through text.
std::string cFloat(double v) {
    char b[40];
    std::snprintf(b, sizeof b, "%.9g", static_cast<double>(static_cast<float>(v)));
    std::string s = b;
    if (s.find_first_of(".e") == std::string::npos) s += ".0";  // "0f" is not a C literal
    return s + "f";
}

std::string cVector(const Vec3& v) {
    return "{" + cFloat(v.x()) + ", " + cFloat(v.y()) + ", " + cFloat(v.z()) + "}";
}

std::string cMatrix(const Eigen::Matrix3d& m) {
    return "{" + cVector(m.row(0).transpose()) + ", " + cVector(m.row(1).transpose()) + ", " +
           cVector(m.row(2).transpose()) + "}";
}

std::string sanitisedGuard(const std::string& name) {
    std::string g = "IMUWB_CALIBRATION_";
    for (const char c : name)
        g += std::isalnum(static_cast<unsigned char>(c))
                 ? static_cast<char>(std::toupper(static_cast<unsigned char>(c)))
                 : '_';
    return g + "_H";
}

std::string parameterLine(const char* name, double value) {
    char b[80];
    std::snprintf(b, sizeof b, "%s,%.7g\n", name, value);
    return b;
}

// The profile's fits are in body axes, v_body = R v_sensor (board_rotation.h). Firmware
// corrects readings in its sensor's axes: with corrected_body = M (R v_sensor - b),
// corrected_body = (M R)(v_sensor - R^T b), and in the sensor's own axes
// R^T corrected_body = (R^T M R)(v_sensor - R^T b).
Vec3 sensorBias(const calib::BoardRotation& r, const Vec3& body_bias) {
    return r.sensor_to_body.transpose() * body_bias;
}
Eigen::Matrix3d inSensorAxes(const calib::BoardRotation& r, const Eigen::Matrix3d& body_matrix) {
    return r.sensor_to_body.transpose() * body_matrix * r.sensor_to_body;
}

// The polynomials' coefficient vectors (one per power, over the three axes) in the sensor's
// axes: both autopilots subtract the thermal offset before their board rotation
// (../shared/notes/thermal-calibration.md), the profile is in body axes (board_rotation.h).
std::array<Vec3, 4> sensorFrameCoefficients(const std::array<calib::ThermalPolynomial, 3>& polys,
                                            const calib::BoardRotation& rotation) {
    std::array<Vec3, 4> out;
    for (int k = 0; k < 4; ++k)
        out[static_cast<std::size_t>(k)] = sensorBias(
            rotation,
            Vec3(polys[0].coefficients(k), polys[1].coefficients(k), polys[2].coefficients(k)));
    return out;
}

// The same polynomial about another reference: with d = x + delta (delta = new - old
// reference), c'_j = sum_{k >= j} c_k binom(k, j) delta^(k - j).
std::array<Vec3, 4> aboutReference(const std::array<Vec3, 4>& c, double delta) {
    static constexpr double kBinomial[4][4] = {
        {1, 0, 0, 0}, {1, 1, 0, 0}, {1, 2, 1, 0}, {1, 3, 3, 1}};
    std::array<Vec3, 4> out;
    for (int j = 0; j < 4; ++j) {
        out[static_cast<std::size_t>(j)] = Vec3::Zero();
        for (int k = j; k < 4; ++k)
            out[static_cast<std::size_t>(j)] +=
                c[static_cast<std::size_t>(k)] * kBinomial[k][j] * std::pow(delta, k - j);
    }
    return out;
}

// Roll, pitch, yaw [deg] of R = Rz(yaw) Ry(pitch) Rx(roll) (board_rotation.h).
Vec3 rollPitchYaw_deg(const Eigen::Matrix3d& r) {
    constexpr double kDeg = 180.0 / 3.14159265358979323846;
    return Vec3(std::atan2(r(2, 1), r(2, 2)), -std::asin(std::clamp(r(2, 0), -1.0, 1.0)),
                std::atan2(r(1, 0), r(0, 0))) *
           kDeg;
}

// ArduPilot's AHRS_ORIENTATION for the profile's rotation, or its first custom rotation
// (ROTATION_CUSTOM_1 = 101, CUST_ROT1_*: Euler 321 angles [deg], AP_CustomRotations).
std::string ardupilotOrientation(const calib::BoardRotation& r) {
    int number = -1;
    if (r.spec.rfind("ardupilot:", 0) == 0) number = std::stoi(r.spec.substr(10));
    // PX4's SENS_BOARD_ROT and ArduPilot's list agree up to 40 (board_rotation.h).
    if (r.spec.rfind("px4:", 0) == 0 && std::stoi(r.spec.substr(4)) <= 40)
        number = std::stoi(r.spec.substr(4));
    if (number >= 0) return parameterLine("AHRS_ORIENTATION", number);
    const Vec3 rpy = rollPitchYaw_deg(r.sensor_to_body);
    return parameterLine("AHRS_ORIENTATION", 101) + parameterLine("CUST_ROT_ENABLE", 1) +
           parameterLine("CUST_ROT1_ROLL", rpy.x()) + parameterLine("CUST_ROT1_PITCH", rpy.y()) +
           parameterLine("CUST_ROT1_YAW", rpy.z());
}

std::string px4Line(const std::string& name, double value, bool integer = false) {
    char b[96];
    if (integer)
        std::snprintf(b, sizeof b, "1\t1\t%s\t%d\t6\n", name.c_str(), static_cast<int>(value));
    else
        std::snprintf(b, sizeof b, "1\t1\t%s\t%.9g\t9\n", name.c_str(), value);
    return b;
}

}  // namespace

namespace {

// PX4's SENS_BOARD_ROT for the profile's rotation, or none and the level adjustment
// SENS_BOARD_{X,Y,Z}_OFF [deg] (Euler 321, sensor_calibration/Utilities GetSensorLevelAdjustment).
// A profile without a rotation writes none: the vehicle's own stays (a flight controller
// mounted yaw-180 would otherwise be set to 0; the CAL_* values hold whatever it is).
std::string px4Orientation(const calib::BoardRotation& r) {
    if (r.isIdentity())
        return "# No board rotation in the profile: SENS_BOARD_ROT is left as the vehicle has "
               "it.\n";
    int number = -1;
    if (r.spec.rfind("px4:", 0) == 0) number = std::stoi(r.spec.substr(4));
    if (r.spec.rfind("ardupilot:", 0) == 0 && std::stoi(r.spec.substr(10)) <= 40)
        number = std::stoi(r.spec.substr(10));
    if (number >= 0)
        return "# Board rotation " + r.description +
               ": SENS_BOARD_ROT; the level trims "
               "SENS_BOARD_{X,Y,Z}_OFF are left as they are (they add to it).\n" +
               px4Line("SENS_BOARD_ROT", number, true);
    const Vec3 rpy = rollPitchYaw_deg(r.sensor_to_body);
    return "# Board rotation " + r.description +
           " (off PX4's table): SENS_BOARD_ROT 0 and the "
           "level trims SENS_BOARD_{X,Y,Z}_OFF, which replace the vehicle's.\n" +
           px4Line("SENS_BOARD_ROT", 0, true) + px4Line("SENS_BOARD_X_OFF", rpy.x()) +
           px4Line("SENS_BOARD_Y_OFF", rpy.y()) + px4Line("SENS_BOARD_Z_OFF", rpy.z());
}

std::string px4Vector(const std::string& prefix, const char* suffix, const Vec3& v) {
    return px4Line(prefix + "X" + suffix, v.x()) + px4Line(prefix + "Y" + suffix, v.y()) +
           px4Line(prefix + "Z" + suffix, v.z());
}

// What a matrix that PX4 cannot hold leaves out, as a comment; "" when nothing.
std::string notHeld(const char* what, double size, const char* why) {
    if (!(size > 1e-9)) return {};
    char b[220];
    std::snprintf(b, sizeof b, "# not exported: %s (up to %.2g; %s)\n", what, size, why);
    return b;
}

}  // namespace

// PX4 corrects in the sensor's axes and then turns by the board rotation
// (src/lib/sensor_calibration: Magnetometer::Correct R (S (raw - OFF)), S symmetric from
// SCALE and ODIAG, in gauss; Accelerometer R (diag(SCALE) (raw - OFF)); Gyroscope R (raw - OFF)),
// so each section is written in the sensor's axes (sensorBias, inSensorAxes).
std::string px4Parameters(const calib::CalibrationProfile& p, const std::string& name) {
    if (!p.magnetometer && !p.accelerometer && !p.gyroscope && !p.thermal)
        throw ExportError(
            "the profile has no magnetometer, accelerometer, gyroscope or thermal calibration");
    std::string s = "# PX4 parameters from IMU Workbench profile " + name + " (board '" + p.board +
                    "', " + p.created_utc + "), instance 0 of each sensor.\n";
    if (p.magnetometer || p.accelerometer || p.gyroscope) {
        // Written as 0 (new user's walk), the ids told PX4 "no sensor": loaded as it was, the
        // file unmatched the vehicle's calibration from its sensors.
        s += "# CAL_MAG0_ID, CAL_ACC0_ID and CAL_GYRO0_ID are not written: the vehicle's own stay, "
             "so these values apply to the sensors its slot 0 holds (PX4 takes a calibration by "
             "its sensor's device_id: check they are the board's). Offsets and scales are in the "
             "sensor's axes, turned by SENS_BOARD_ROT after (an external magnetometer by its "
             "CAL_MAG0_ROT instead).\n";
        s += px4Orientation(p.board_rotation);
    }
    if (p.magnetometer) {
        const calib::MagnetometerCalibration& m = *p.magnetometer;
        const Eigen::Matrix3d w = inSensorAxes(p.board_rotation, m.soft_iron);
        s += px4Vector("CAL_MAG0_", "OFF", sensorBias(p.board_rotation, m.hard_iron_uT) / 100.0);
        s += px4Vector("CAL_MAG0_", "SCALE", w.diagonal());
        s += px4Vector("CAL_MAG0_", "ODIAG", Vec3(w(0, 1), w(0, 2), w(1, 2)));
        s += notHeld("the soft iron's asymmetric part", (w - w.transpose()).cwiseAbs().maxCoeff(),
                     "PX4's matrix is symmetric");
        s += notHeld("the magnetometer's rotation to the accelerometer [rad]",
                     m.alignment_rad.norm(), "PX4 has no parameter for it");
    }
    if (p.accelerometer) {
        const calib::AccelerometerCalibration& a = *p.accelerometer;
        const Eigen::Matrix3d k =
            inSensorAxes(p.board_rotation, Eigen::Matrix3d(a.scale.asDiagonal()));
        s += px4Vector("CAL_ACC0_", "OFF", sensorBias(p.board_rotation, a.bias_mps2));
        s += px4Vector("CAL_ACC0_", "SCALE", k.diagonal());
        s += notHeld("the scale's cross-axis terms in the sensor's axes",
                     (k - Eigen::Matrix3d(k.diagonal().asDiagonal())).cwiseAbs().maxCoeff(),
                     "from the board rotation; PX4 scales per axis only");
        s += notHeld("the accelerometer's misalignment [rad]", a.misalignment_rad.norm(),
                     "PX4 scales per axis only");
    }
    if (p.gyroscope) {
        const calib::GyroCalibration& g = *p.gyroscope;
        // A thermal gyro curve is the whole bias (calibration_profile.h, Corrector) and PX4
        // subtracts both TC_G0 and CAL_GYRO0_*OFF: the offset is then the curve's alone.
        const bool thermal_bias = p.thermal && p.thermal->has_gyro;
        if (thermal_bias)
            s += "# CAL_GYRO0_*OFF 0: the gyro's bias is the thermal curve's (TC_G0_X0_* at "
                 "TC_G0_TREF), which PX4 subtracts as well\n";
        s += px4Vector("CAL_GYRO0_", "OFF",
                       thermal_bias ? Vec3::Zero() : sensorBias(p.board_rotation, g.bias_radps));
        s += notHeld("the gyro's scale error", (g.scale - Vec3::Ones()).cwiseAbs().maxCoeff(),
                     "PX4's gyro calibration is an offset only");
        s += notHeld("the gyro's misalignment [rad]", g.misalignment_rad.norm(),
                     "PX4's gyro calibration is an offset only");
    }
    if (p.thermal) {
        const calib::ThermalCalibration& t = *p.thermal;
        s += "# Thermal compensation: TC_G0_ID and TC_A0_ID are not written (PX4 compensates a "
             "sensor whose device_id they hold: set them if the vehicle's are not the board's); "
             "the offsets are in the sensor's axes.\n";
        auto sensor = [&](const char* type, const std::array<calib::ThermalPolynomial, 3>& polys) {
            const std::array<Vec3, 4> c = sensorFrameCoefficients(polys, p.board_rotation);
            s += px4Line(std::string("TC_") + type + "_ENABLE", 1, true);
            for (int k = 0; k < 4; ++k)
                for (int a = 0; a < 3; ++a)
                    s += px4Line("TC_" + std::string(type) + "0_X" + std::to_string(k) + "_" +
                                     std::to_string(a),
                                 c[static_cast<std::size_t>(k)](a));
            s += px4Line(std::string("TC_") + type + "0_TREF", t.reference_C);
            s += px4Line(std::string("TC_") + type + "0_TMIN", t.min_C);
            s += px4Line(std::string("TC_") + type + "0_TMAX", t.max_C);
        };
        if (t.has_gyro) sensor("G", t.gyro_radps);
        if (t.has_accel) sensor("A", t.accel_mps2);
    }
    return s;
}

std::string failedGateNote(const std::string& failed, bool c_comment) {
    if (failed.empty()) return {};
    const std::string text = "WARNING: this profile failed its quality gate: " + failed;
    return c_comment ? "/* " + text + " */\n" : "# " + text + "\n";
}

std::string firmwareHeader(const calib::CalibrationProfile& p, const std::string& name) {
    if (!p.magnetometer && !p.accelerometer && !p.gyroscope && !p.thermal)
        throw ExportError("the profile has no sensor calibration to export");
    const std::string guard = sanitisedGuard(name);
    std::string h;
    h += "/* Calibration of board '" + p.board + "', made " + p.created_utc +
         " by IMU Workbench from " + p.source.file + ".\n";
    h += " * corrected = M (raw - b) for each sensor, units: uT, m/s^2, rad/s: raw and b in the\n"
         " * sensor's axes as the firmware reads them, corrected in the body's (M includes the\n"
         " * board rotation '" +
         p.board_rotation.description + "'). */\n";
    h += "/* Generated file: regenerate it rather than editing it. C99, no dependencies. */\n";
    h += "#ifndef " + guard + "\n#define " + guard + "\n\n";
    auto sensor = [&](const std::string& prefix, const char* unit, const Vec3& b,
                      const Eigen::Matrix3d& m) {
        std::string upper = prefix;
        for (char& c : upper) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
        h += "#define IMUWB_HAVE_" + upper + " 1\n";
        h += std::string("static const float imuwb_") + prefix + "_bias_" + unit +
             "[3] = " + cVector(b) + ";\n";
        h += std::string("static const float imuwb_") + prefix + "_matrix[3][3] = " + cMatrix(m) +
             ";\n\n";
    };
    if (p.magnetometer) {
        h += "/* Magnetometer: hard iron, and soft iron times the alignment to the accelerometer. "
             "*/\n";
        sensor("mag", "uT", sensorBias(p.board_rotation, p.magnetometer->hard_iron_uT),
               p.magnetometer->correctionMatrix() * p.board_rotation.sensor_to_body);
        h += "static const float imuwb_mag_field_uT = " + cFloat(p.magnetometer->field_norm_uT) +
             ";\n\n";
    }
    if (p.accelerometer) {
        h += "/* Accelerometer: bias; misalignment times scale. */\n";
        sensor("acc", "mps2", sensorBias(p.board_rotation, p.accelerometer->bias_mps2),
               p.accelerometer->correctionMatrix() * p.board_rotation.sensor_to_body);
    }
    if (p.gyroscope) {
        h += "/* Gyro: bias at calibration time (it changes at every power-up: re-measure it at\n"
             " * rest if the firmware can); misalignment times scale. */\n";
        sensor("gyro", "radps", sensorBias(p.board_rotation, p.gyroscope->bias_radps),
               p.gyroscope->correctionMatrix() * p.board_rotation.sensor_to_body);
    }
    if (p.thermal) {
        const calib::ThermalCalibration& t = *p.thermal;
        h += "/* Bias against temperature: bias[a] = sum_k c[a][k] (T - ref)^k, T clamped to\n"
             " * [min, max]; the gyro's replaces imuwb_gyro_bias_radps, the accelerometer's is "
             "added to\n * imuwb_acc_bias_mps2 (it is the change from ref). Sensor axes, as the "
             "biases. */\n";
        h += "#define IMUWB_HAVE_THERMAL 1\n";
        h += "static const float imuwb_thermal_ref_C = " + cFloat(t.reference_C) + ";\n";
        h += "static const float imuwb_thermal_min_C = " + cFloat(t.min_C) + ";\n";
        h += "static const float imuwb_thermal_max_C = " + cFloat(t.max_C) + ";\n";
        auto table = [&](const char* what, const std::array<calib::ThermalPolynomial, 3>& polys) {
            const std::array<Vec3, 4> c = sensorFrameCoefficients(polys, p.board_rotation);
            h += std::string("static const float imuwb_thermal_") + what + "[3][4] = {";
            for (int a = 0; a < 3; ++a) {
                h += a ? ", {" : "{";
                for (int k = 0; k < 4; ++k)
                    h += (k ? ", " : "") + cFloat(c[static_cast<std::size_t>(k)](a));
                h += "}";
            }
            h += "};\n";
        };
        table(t.has_gyro ? "gyro_radps" : "gyro_radps_unused", t.gyro_radps);
        table(t.has_accel ? "acc_mps2" : "acc_mps2_unused", t.accel_mps2);
        h += "static inline void imuwb_thermal_bias(const float c[3][4], float t_C, float out[3]) "
             "{\n"
             "    const float d = (t_C < imuwb_thermal_min_C   ? imuwb_thermal_min_C\n"
             "                     : t_C > imuwb_thermal_max_C ? imuwb_thermal_max_C\n"
             "                                                 : t_C) - imuwb_thermal_ref_C;\n"
             "    int a;\n"
             "    for (a = 0; a < 3; ++a) out[a] = c[a][0] + d * (c[a][1] + d * (c[a][2] + d * "
             "c[a][3]));\n"
             "}\n\n";
    }
    h += "/* out = matrix (raw - bias) */\n";
    h += "static inline void imuwb_correct(const float matrix[3][3], const float bias[3],\n"
         "                                 const float raw[3], float out[3]) {\n"
         "    const float d[3] = {raw[0] - bias[0], raw[1] - bias[1], raw[2] - bias[2]};\n"
         "    int i;\n"
         "    for (i = 0; i < 3; ++i)\n"
         "        out[i] = matrix[i][0] * d[0] + matrix[i][1] * d[1] + matrix[i][2] * d[2];\n"
         "}\n\n";
    h += "#endif /* " + guard + " */\n";
    return h;
}

std::string ardupilotParameters(const calib::CalibrationProfile& p, const std::string& name) {
    if (!p.magnetometer && !p.accelerometer && !p.thermal)
        throw ExportError(
            "the profile has no magnetometer, accelerometer or thermal calibration (ArduPilot "
            "measures its gyro offsets itself at every boot)");
    std::string s;
    s += "# ArduPilot parameters from IMU Workbench profile " + name + " (board '" + p.board +
         "', " + p.created_utc + ")\n";
    if (p.board_rotation.isIdentity()) {
        s += "# Sensor axes as recorded (no board rotation); check COMPASS_ORIENT and "
             "AHRS_ORIENTATION on the vehicle.\n";
    } else {
        // ArduPilot applies INS_ACC* before turning the reading by AHRS_ORIENTATION
        // (AP_InertialSensor_Backend::_rotate_and_correct_accel) and the COMPASS_* after
        // (AP_Compass_Backend: rotate_field, then correct_field).
        s += "# Board rotation " + p.board_rotation.description + " (" + p.board_rotation.spec +
             "): INS_ACC* in the sensor's axes, COMPASS_* in the body's (an internal compass, "
             "or an external one whose COMPASS_ORIENT turns it to the body)\n";
        s += ardupilotOrientation(p.board_rotation);
    }
    if (p.magnetometer) {
        const calib::MagnetometerCalibration& m = *p.magnetometer;
        const Vec3 ofs_mgauss = -10.0 * m.hard_iron_uT;  // 1 uT = 10 mGauss
        s += parameterLine("COMPASS_OFS_X", ofs_mgauss.x());
        s += parameterLine("COMPASS_OFS_Y", ofs_mgauss.y());
        s += parameterLine("COMPASS_OFS_Z", ofs_mgauss.z());
        s += parameterLine("COMPASS_DIA_X", m.soft_iron(0, 0));
        s += parameterLine("COMPASS_DIA_Y", m.soft_iron(1, 1));
        s += parameterLine("COMPASS_DIA_Z", m.soft_iron(2, 2));
        s += parameterLine("COMPASS_ODI_X", m.soft_iron(0, 1));
        s += parameterLine("COMPASS_ODI_Y", m.soft_iron(0, 2));
        s += parameterLine("COMPASS_ODI_Z", m.soft_iron(1, 2));
        if (m.alignment_rad.norm() > 0.0) {
            char b[160];
            std::snprintf(b, sizeof b,
                          "# not exported: the magnetometer's %.2f deg rotation to the "
                          "accelerometer (ArduPilot has no parameter for it)\n",
                          m.alignment_rad.norm() * 180.0 / 3.14159265358979);
            s += b;
        }
    }
    if (p.accelerometer) {
        const calib::AccelerometerCalibration& a = *p.accelerometer;
        const Vec3 offsets = sensorBias(p.board_rotation, a.bias_mps2);
        const Eigen::Matrix3d scale =
            inSensorAxes(p.board_rotation, Eigen::Matrix3d(a.scale.asDiagonal()));
        s += parameterLine("INS_ACCOFFS_X", offsets.x());
        s += parameterLine("INS_ACCOFFS_Y", offsets.y());
        s += parameterLine("INS_ACCOFFS_Z", offsets.z());
        s += parameterLine("INS_ACCSCAL_X", scale(0, 0));
        s += parameterLine("INS_ACCSCAL_Y", scale(1, 1));
        s += parameterLine("INS_ACCSCAL_Z", scale(2, 2));
        // Under a rotation that is not a multiple of 90 deg, per-axis scales mix across axes.
        const double cross =
            (scale - Eigen::Matrix3d(scale.diagonal().asDiagonal())).cwiseAbs().maxCoeff();
        if (cross > 1e-9) {
            char b[200];
            std::snprintf(b, sizeof b,
                          "# not exported: the scale's cross-axis terms in the sensor's axes (up "
                          "to %.2g, from the board rotation; ArduPilot scales per axis only)\n",
                          cross);
            s += b;
        }
        if (a.misalignment_rad.norm() > 0.0)
            s += "# not exported: the accelerometer's misalignment (ArduPilot scales per axis "
                 "only)\n";
    }
    if (p.gyroscope) {
        // A new user's walk: the profile's gyro scale and misalignment went nowhere, unsaid.
        const calib::GyroCalibration& g = *p.gyroscope;
        const char* why = "ArduPilot's gyro calibration is the offsets it measures at every boot";
        s += "# not exported: the gyro's bias (" + std::string(why) + ")\n";
        s += notHeld("the gyro's scale error", (g.scale - Vec3::Ones()).cwiseAbs().maxCoeff(), why);
        s += notHeld("the gyro's misalignment [rad]", g.misalignment_rad.norm(), why);
    }
    if (p.thermal) {
        // ArduPilot's INS_TCAL: a fixed reference of 35 deg C, no constant term, coefficients
        // times 1e6, in the sensor's axes (AP_InertialSensor_tempcal.cpp).
        const calib::ThermalCalibration& t = *p.thermal;
        constexpr double kArduPilotReference_C = 35.0;
        s += "# thermal compensation (INS_TCAL1, firmware with the fixed 35 deg C reference); set "
             "INS_ACC1_CALTEMP and INS_GYR1_CALTEMP to the temperature of the offsets' "
             "calibration\n";
        s += parameterLine("INS_TCAL1_ENABLE", 1);
        s += parameterLine("INS_TCAL1_TMIN", t.min_C);
        s += parameterLine("INS_TCAL1_TMAX", t.max_C);
        auto sensor = [&](const char* type, const std::array<calib::ThermalPolynomial, 3>& polys) {
            const std::array<Vec3, 4> c =
                aboutReference(sensorFrameCoefficients(polys, p.board_rotation),
                               kArduPilotReference_C - t.reference_C);
            for (int k = 1; k <= 3; ++k)
                for (int axis = 0; axis < 3; ++axis) {
                    const std::string n =
                        std::string("INS_TCAL1_") + type + std::to_string(k) + "_" + "XYZ"[axis];
                    s += parameterLine(n.c_str(), c[static_cast<std::size_t>(k)](axis) * 1e6);
                }
        };
        if (t.has_accel) sensor("ACC", t.accel_mps2);
        if (t.has_gyro) sensor("GYR", t.gyro_radps);
    }
    return s;
}

std::array<std::uint8_t, protocol::kMotionCalPacketBytes> motionCalPacket(
    const calib::CalibrationProfile& p) {
    if (!p.magnetometer)
        throw ExportError("the profile has no magnetometer calibration for MotionCal");
    const calib::MagnetometerCalibration& m = *p.magnetometer;
    // The board applies the packet to its own readings: the sensor's axes.
    protocol::MotionCalValues v;
    v.hard_iron_uT = sensorBias(p.board_rotation, m.hard_iron_uT);
    v.soft_iron = inSensorAxes(p.board_rotation, m.soft_iron);
    v.field_uT = m.field_norm_uT;
    return protocol::encodeMotionCalPacket(v);
}

}  // namespace imuwb::io
