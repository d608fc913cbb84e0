// SPDX-License-Identifier: GPL-3.0-or-later
#include <QProcess>
#include <QTemporaryDir>
#include <QtTest>
#include <bit>
#include <cmath>
#include <cstring>
#include <map>
#include <sstream>

#include "imuwb/calib/board_rotation.h"
#include "imuwb/io/atomic_file.h"
#include "imuwb/io/calibration_exports.h"
#include "imuwb/io/truth_json.h"
#include "imuwb/protocol/motioncal_packet.h"
#include "imuwb/sim/simulator.h"

using namespace imuwb;

namespace {

calib::CalibrationProfile rawBoardTruth() {
    sim::SimulationSpec spec;
    spec.scenario = "static";
    spec.duration_s = 1.0;
    spec.sensor_profile = "raw";
    spec.seed = 5;
    const auto s = sim::simulate(spec);
    calib::CalibrationProfile p = io::truthProfile(spec, s.sensor, s.session);
    p.board = "bench-7";
    return p;
}

float floatAt(const std::uint8_t* bytes) {
    std::uint32_t bits = 0;
    for (int k = 0; k < 4; ++k) bits |= static_cast<std::uint32_t>(bytes[k]) << (8 * k);
    return std::bit_cast<float>(bits);
}

// A thermal section by hand: cubic curves about 30 deg C over 5..55 deg C.
calib::ThermalCalibration thermalSection() {
    calib::ThermalCalibration t;
    t.reference_C = 30.0;
    t.min_C = 5.0;
    t.max_C = 55.0;
    t.has_gyro = t.has_accel = true;
    for (int a = 0; a < 3; ++a) {
        t.gyro_radps[a].order = t.accel_mps2[a].order = 3;
        t.gyro_radps[a].coefficients = Eigen::Vector4d(0.01 * (a + 1), 3e-4, -2e-6 * (a - 1), 4e-8);
        t.accel_mps2[a].coefficients = Eigen::Vector4d(0.0, 3e-3 * (a - 1), 2e-5, -1e-7 * a);
    }
    return t;
}

// name,value lines of an ArduPilot parameter file.
std::map<std::string, double> parameterValues(const std::string& text, char separator) {
    std::map<std::string, double> out;
    std::istringstream in(text);
    std::string line;
    while (std::getline(in, line)) {
        if (line.empty() || line[0] == '#') continue;
        std::vector<std::string> fields;
        std::istringstream l(line);
        std::string f;
        while (std::getline(l, f, separator)) fields.push_back(f);
        if (separator == ',')
            out[fields.at(0)] = std::stod(fields.at(1));
        else
            out[fields.at(2)] = std::stod(fields.at(3));
    }
    return out;
}

}  // namespace

class TestCalibrationExports : public QObject {
    Q_OBJECT
  private slots:
    void crc16ModbusCheckValue() {
        const char* check = "123456789";
        QCOMPARE(protocol::crc16Modbus(std::span(reinterpret_cast<const std::uint8_t*>(check), 9)),
                 std::uint16_t{0x4B37});
    }

    void motionCalPacket() {
        const calib::CalibrationProfile p = rawBoardTruth();
        const auto packet = io::motionCalPacket(p);
        QCOMPARE(packet.size(), std::size_t{68});
        QCOMPARE(packet[0], std::uint8_t{117});
        QCOMPARE(packet[1], std::uint8_t{84});
        // The board's check: the CRC over all 68 bytes (CRC appended low byte first) is 0.
        QCOMPARE(protocol::crc16Modbus(packet), std::uint16_t{0});
        for (int i = 0; i < 6; ++i) QCOMPARE(floatAt(&packet[2 + 4 * i]), 0.0f);
        const calib::MagnetometerCalibration& m = *p.magnetometer;
        for (int i = 0; i < 3; ++i)
            QCOMPARE(floatAt(&packet[26 + 4 * i]), static_cast<float>(m.hard_iron_uT(i)));
        QCOMPARE(floatAt(&packet[38]), static_cast<float>(m.field_norm_uT));
        QCOMPARE(floatAt(&packet[42]), static_cast<float>(m.soft_iron(0, 0)));
        QCOMPARE(floatAt(&packet[54]), static_cast<float>(m.soft_iron(0, 1)));
        QCOMPARE(floatAt(&packet[62]), static_cast<float>(m.soft_iron(1, 2)));
        // A flipped bit breaks the check.
        auto broken = packet;
        broken[30] ^= 0x04;
        QVERIFY(protocol::crc16Modbus(broken) != 0);
    }

    void motionCalNeedsAMagnetometer() {
        calib::CalibrationProfile p = rawBoardTruth();
        p.magnetometer.reset();
        QVERIFY_THROWS_EXCEPTION(io::ExportError, io::motionCalPacket(p));
    }

    void ardupilotParameters() {
        const calib::CalibrationProfile p = rawBoardTruth();
        const QString text = QString::fromStdString(io::ardupilotParameters(p, "p.json"));
        QMap<QString, double> values;
        for (const QString& line : text.split('\n', Qt::SkipEmptyParts)) {
            if (line.startsWith('#')) continue;
            const QStringList f = line.split(',');
            QCOMPARE(f.size(), 2);
            values[f[0]] = f[1].toDouble();
        }
        QCOMPARE(values.size(), 15);
        QVERIFY(std::abs(values["COMPASS_OFS_X"] + 10.0 * p.magnetometer->hard_iron_uT.x()) < 1e-3);
        QVERIFY(std::abs(values["COMPASS_ODI_Z"] - p.magnetometer->soft_iron(1, 2)) < 1e-6);
        QVERIFY(std::abs(values["INS_ACCOFFS_Y"] - p.accelerometer->bias_mps2.y()) < 1e-6);
        QVERIFY(std::abs(values["INS_ACCSCAL_Z"] - p.accelerometer->scale.z()) < 1e-6);
        // What ArduPilot cannot hold is said, not dropped silently.
        QVERIFY(text.contains("not exported: the magnetometer's"));
        QVERIFY(text.contains("not exported: the accelerometer's misalignment"));
        // A new user's walk: the gyro's scale and misalignment went nowhere, unsaid.
        QVERIFY(p.gyroscope && (p.gyroscope->scale - Vec3::Ones()).norm() > 1e-4);
        QVERIFY2(text.contains("not exported: the gyro's bias") &&
                     text.contains("not exported: the gyro's scale error") &&
                     text.contains("not exported: the gyro's misalignment"),
                 qPrintable(text));
    }

    // Under a board rotation the profile is in body axes; each export must be in the axes its
    // target applies it in (before: all of them were written in body axes, so a Z-up MotionCal
    // board or an ArduPilot with AHRS_ORIENTATION set got its offsets on the wrong axes).
    void exportsUnderABoardRotationAreInTheirTargetsAxes() {
        for (const char* spec : {"ardupilot:6", "px4:12", "rpy:10,-20,35"}) {
            calib::CalibrationProfile p = rawBoardTruth();
            p.board_rotation = calib::parseBoardRotation(spec);
            const Eigen::Matrix3d r = p.board_rotation.sensor_to_body;
            const Vec3 reading_sensor(31.5, -12.25, 44.0);  // a magnetometer reading [uT]
            const Vec3 acc_sensor(1.5, -2.0, -9.5);
            // What the workbench makes of it: turned to the body, then calibrated there.
            const calib::MagnetometerCalibration& m = *p.magnetometer;
            const Vec3 mag_body = m.soft_iron * (r * reading_sensor - m.hard_iron_uT);
            const calib::AccelerometerCalibration& a = *p.accelerometer;
            const Vec3 acc_body = a.scale.asDiagonal() * (r * acc_sensor - a.bias_mps2);

            // MotionCal: the board applies W (raw - b) to its own readings.
            const auto packet = io::motionCalPacket(p);
            const auto mc = protocol::decodeMotionCalPacket(packet);
            QVERIFY(mc);
            const Vec3 mc_sensor = mc->soft_iron * (reading_sensor - mc->hard_iron_uT);
            QVERIFY2((r * mc_sensor - mag_body).norm() < 1e-4, spec);

            // ArduPilot: accelerometer offsets and scales in the sensor's axes, then
            // AHRS_ORIENTATION; compass corrected in the body's axes.
            const std::string text = io::ardupilotParameters(p, "p.json");
            const auto ap = parameterValues(text, ',');
            const Vec3 ofs(ap.at("INS_ACCOFFS_X"), ap.at("INS_ACCOFFS_Y"), ap.at("INS_ACCOFFS_Z"));
            const Vec3 scl(ap.at("INS_ACCSCAL_X"), ap.at("INS_ACCSCAL_Y"), ap.at("INS_ACCSCAL_Z"));
            const Vec3 ap_body = r * scl.cwiseProduct(acc_sensor - ofs);
            const bool right_angles = std::string(spec) != "rpy:10,-20,35";
            if (right_angles) {
                QVERIFY2((ap_body - acc_body).norm() < 1e-5, spec);
                QVERIFY(text.find("cross-axis") == std::string::npos);
            } else {
                // Offsets still exact; the per-axis scale cannot carry the mixing: said so.
                QVERIFY((r * ofs - a.bias_mps2).norm() < 1e-6);
                QVERIFY(text.find("not exported: the scale's cross-axis terms") !=
                        std::string::npos);
            }
            QVERIFY(std::abs(ap.at("COMPASS_OFS_X") + 10.0 * m.hard_iron_uT.x()) < 1e-3);
            QVERIFY(ap.count("AHRS_ORIENTATION"));
            if (std::string(spec) == "ardupilot:6") QCOMPARE(ap.at("AHRS_ORIENTATION"), 6.0);
            if (std::string(spec) == "px4:12") QCOMPARE(ap.at("AHRS_ORIENTATION"), 12.0);
            if (!right_angles) {
                QCOMPARE(ap.at("AHRS_ORIENTATION"), 101.0);
                QVERIFY(std::abs(ap.at("CUST_ROT1_ROLL") - 10.0) < 1e-4);
                QVERIFY(std::abs(ap.at("CUST_ROT1_PITCH") + 20.0) < 1e-4);
                QVERIFY(std::abs(ap.at("CUST_ROT1_YAW") - 35.0) < 1e-4);
            }
        }
    }

    // The header compiles as strict C99 and corrects a reading as applyCalibration does.
    // Issue 13, point 4: the thermal section as PX4's TC_* and ArduPilot's INS_TCAL1_*, each
    // evaluated the way its firmware does (../shared/notes/thermal-calibration.md) and checked
    // against the profile's own curves.
    void thermalExportsAgreeWithTheProfile() {
        calib::CalibrationProfile p;
        p.board = "soak";
        p.thermal = thermalSection();
        const calib::ThermalCalibration& t = *p.thermal;
        const auto px4 = parameterValues(io::px4Parameters(p, "soak"), '\t');
        const auto ap = parameterValues(io::ardupilotParameters(p, "soak"), ',');
        QCOMPARE(px4.at("TC_G_ENABLE"), 1.0);
        QCOMPARE(px4.at("TC_A0_TREF"), 30.0);
        QCOMPARE(ap.at("INS_TCAL1_TMAX"), 55.0);
        for (const double temp : {5.0, 17.0, 30.0, 48.5, 55.0}) {
            const Vec3 gyro = t.gyroBias(temp), shift = t.accelerometerShift(temp);
            for (int a = 0; a < 3; ++a) {
                // PX4: offset = sum_n X_n d^n, d = T - TREF.
                const double d = temp - px4.at("TC_G0_TREF");
                double g = 0.0, d_n = 1.0;
                for (int n = 0; n < 4; ++n, d_n *= d)
                    g += px4.at("TC_G0_X" + std::to_string(n) + "_" + std::to_string(a)) * d_n;
                QVERIFY(std::abs(g - gyro(a)) < 1e-7 * (1.0 + std::abs(gyro(a))));
                // ArduPilot: v - P(T - 35) + P(Tcal - 35), P without a constant, x 1e-6;
                // with Tcal = TREF the accelerometer's shift is ours.
                auto poly = [&](double x) {
                    double v = 0.0;
                    for (int k = 1; k <= 3; ++k)
                        v += ap.at(std::string("INS_TCAL1_ACC") + std::to_string(k) + "_" +
                                   "XYZ"[a]) *
                             1e-6 * std::pow(x, k);
                    return v;
                };
                const double ap_shift = poly(temp - 35.0) - poly(t.reference_C - 35.0);
                QVERIFY2(std::abs(ap_shift - shift(a)) < 1e-6,
                         qPrintable(QString("%1 vs %2").arg(ap_shift).arg(shift(a))));
            }
        }
        calib::CalibrationProfile none;
        QVERIFY_THROWS_EXCEPTION(io::ExportError, io::px4Parameters(none, "x"));
    }

    // Measured: `export --format px4` refused every profile without a thermal section ("no
    // thermal section"), so a PX4 user had no CAL_MAG0_* / CAL_ACC0_* / CAL_GYRO0_*. Each is
    // applied here as PX4's sensor_calibration applies it (corrected = R_board (S (raw - OFF))
    // for the magnetometer in gauss, R_board (diag(SCALE) (raw - OFF)) for the accelerometer,
    // R_board (raw - OFF) for the gyro) and must give what the workbench makes of the reading.
    void px4CalibrationParametersCorrectAsPx4Does() {
        for (const char* spec : {"none", "px4:12", "rpy:10,-20,35"}) {
            calib::CalibrationProfile p = rawBoardTruth();
            p.board_rotation = calib::parseBoardRotation(spec);
            const Eigen::Matrix3d r = p.board_rotation.sensor_to_body;
            const std::string text = io::px4Parameters(p, "p.json");
            const auto px4 = parameterValues(text, '\t');
            auto vec = [&](const std::string& prefix, const char* suffix) {
                return Vec3(px4.at(prefix + "X" + suffix), px4.at(prefix + "Y" + suffix),
                            px4.at(prefix + "Z" + suffix));
            };
            const calib::MagnetometerCalibration& m = *p.magnetometer;
            const Vec3 mag_sensor(31.5, -12.25, 44.0);  // uT
            const Vec3 off = vec("CAL_MAG0_", "OFF"), scale = vec("CAL_MAG0_", "SCALE"),
                       odiag = vec("CAL_MAG0_", "ODIAG");
            Eigen::Matrix3d s;
            s << scale.x(), odiag.x(), odiag.y(), odiag.x(), scale.y(), odiag.z(), odiag.y(),
                odiag.z(), scale.z();
            const Vec3 px4_mag_body_uT = 100.0 * (r * (s * (mag_sensor / 100.0 - off)));
            const Vec3 ours = m.soft_iron * (r * mag_sensor - m.hard_iron_uT);
            QVERIFY2(
                (px4_mag_body_uT - ours).norm() < 1e-4,
                qPrintable(
                    QString("%1: %2 uT apart").arg(spec).arg((px4_mag_body_uT - ours).norm())));
            const calib::AccelerometerCalibration& a = *p.accelerometer;
            const Vec3 acc_sensor(1.5, -2.0, -9.5);
            const Vec3 px4_acc_body =
                r * vec("CAL_ACC0_", "SCALE").cwiseProduct(acc_sensor - vec("CAL_ACC0_", "OFF"));
            const Vec3 acc_body = a.scale.asDiagonal() * (r * acc_sensor - a.bias_mps2);
            if (std::string(spec) != "rpy:10,-20,35")
                QVERIFY2((px4_acc_body - acc_body).norm() < 1e-5, spec);
            QVERIFY((r * vec("CAL_ACC0_", "OFF") - a.bias_mps2).norm() < 1e-6);
            QVERIFY((r * vec("CAL_GYRO0_", "OFF") - p.gyroscope->bias_radps).norm() < 1e-9);
            // The rotation: PX4's own number, else the level adjustment's Euler angles; none
            // without one (the vehicle's own stays).
            if (std::string(spec) == "none") QVERIFY(!px4.count("SENS_BOARD_ROT"));
            if (std::string(spec) == "px4:12") QCOMPARE(px4.at("SENS_BOARD_ROT"), 12.0);
            if (std::string(spec) == "rpy:10,-20,35") {
                QCOMPARE(px4.at("SENS_BOARD_ROT"), 0.0);
                QVERIFY(std::abs(px4.at("SENS_BOARD_X_OFF") - 10.0) < 1e-4);
                QVERIFY(std::abs(px4.at("SENS_BOARD_Y_OFF") + 20.0) < 1e-4);
                QVERIFY(std::abs(px4.at("SENS_BOARD_Z_OFF") - 35.0) < 1e-4);
            }
            // What PX4 cannot hold is said.
            QVERIFY(text.find("not exported: the accelerometer's misalignment") !=
                    std::string::npos);
            QVERIFY(text.find("CAL_MAG0_ID") != std::string::npos);
            // A new user's walk: the file set CAL_MAG0_ID, CAL_ACC0_ID and CAL_GYRO0_ID to 0,
            // which PX4 reads as "no sensor": loaded as it was, it unmatched the vehicle's
            // calibration from its sensors. No id is written; the vehicle's own stay.
            for (const auto& [parameter, value] : px4)
                QVERIFY2(parameter.size() < 3 || parameter.compare(parameter.size() - 3, 3, "_ID"),
                         parameter.c_str());
        }
        // With a thermal gyro curve, the curve is the whole bias: PX4 subtracts TC_G0 and
        // CAL_GYRO0_*OFF both, so the offset is 0 (the review: the bias was taken off twice).
        calib::CalibrationProfile p = rawBoardTruth();
        p.thermal = thermalSection();
        const auto px4 = parameterValues(io::px4Parameters(p, "p.json"), '\t');
        for (const char* axis : {"X", "Y", "Z"})
            QCOMPARE(px4.at(std::string("CAL_GYRO0_") + axis + "OFF"), 0.0);
        QVERIFY(px4.count("TC_G0_X0_0"));
        QVERIFY(!px4.count("TC_G0_ID") && !px4.count("CAL_GYRO0_ID"));
    }

    void firmwareHeaderCompilesAndAgrees_data() {
        QTest::addColumn<QString>("rotation");
        QTest::newRow("none") << "none";
        QTest::newRow("ardupilot:8") << "ardupilot:8";
        QTest::newRow("rpy") << "rpy:10,-20,35";
    }

    void firmwareHeaderCompilesAndAgrees() {
        QFETCH(QString, rotation);
        calib::CalibrationProfile p = rawBoardTruth();
        p.thermal = thermalSection();
        p.board_rotation = calib::parseBoardRotation(rotation.toStdString());
        const Eigen::Matrix3d r = p.board_rotation.sensor_to_body;
        QTemporaryDir dir;
        io::writeFileAtomically(dir.filePath("board_cal.h").toStdString(),
                                io::firmwareHeader(p, "board_cal"));
        io::writeFileAtomically(
            dir.filePath("main.c").toStdString(),
            "#include <stdio.h>\n#include \"board_cal.h\"\n"
            "int main(void) {\n"
            "  const float raw[3] = {12.5f, -40.25f, 3.0f};\n  float o[3];\n"
            "  imuwb_correct(imuwb_mag_matrix, imuwb_mag_bias_uT, raw, o);\n"
            "  printf(\"%.6f %.6f %.6f\\n\", o[0], o[1], o[2]);\n"
            "  imuwb_correct(imuwb_gyro_matrix, imuwb_gyro_bias_radps, raw, o);\n"
            "  printf(\"%.6f %.6f %.6f\\n\", o[0], o[1], o[2]);\n"
            "  imuwb_thermal_bias(imuwb_thermal_gyro_radps, 70.0f, o);\n"
            "  printf(\"%.9f %.9f %.9f\\n\", o[0], o[1], o[2]);\n  return 0;\n}\n");
        QProcess cc;
        cc.setWorkingDirectory(dir.path());
        cc.start(IMUWB_C_COMPILER,
                 {"-std=c99", "-Wall", "-Wextra", "-pedantic", "-Werror", "main.c", "-o", "main"});
        QVERIFY(cc.waitForFinished(60000));
        QVERIFY2(cc.exitCode() == 0, cc.readAllStandardError().constData());
        QProcess run;
        run.start(dir.filePath("main"), {});
        QVERIFY(run.waitForFinished(10000));
        const QStringList lines = QString(run.readAllStandardOutput()).split('\n');
        ImuSample raw;  // the firmware's reading in the sensor's axes, turned as the workbench does
        raw.mag_uT = raw.gyro_radps = r * Vec3(12.5, -40.25, 3.0);
        calib::CalibrationProfile without_thermal = p;
        without_thermal.thermal.reset();
        const ImuSample c = calib::applyCalibration(without_thermal, raw);
        const QStringList mag = lines[0].split(' '), gyro = lines[1].split(' ');
        // 70 deg C lies above the range: clamped to 55, as the profile's own curve.
        const QStringList thermal = lines[2].split(' ');
        const Vec3 hot = r.transpose() * p.thermal->gyroBias(70.0);  // in the sensor's axes
        for (int i = 0; i < 3; ++i) QVERIFY(std::abs(thermal[i].toDouble() - hot(i)) < 1e-6);
        for (int i = 0; i < 3; ++i) {
            QVERIFY(std::abs(mag[i].toDouble() - c.mag_uT(i)) <
                    1e-3 * std::abs(c.mag_uT(i)) + 1e-4);
            QVERIFY(std::abs(gyro[i].toDouble() - c.gyro_radps(i)) <
                    1e-4 * std::abs(c.gyro_radps(i)) + 1e-5);
        }
    }
};

QTEST_GUILESS_MAIN(TestCalibrationExports)
#include "test_calibration_exports.moc"
