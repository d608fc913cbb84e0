// SPDX-License-Identifier: GPL-3.0-or-later
#include <QTemporaryDir>
#include <QtTest>

#include "imuwb/io/atomic_file.h"
#include "imuwb/io/calibration_json.h"
#include "imuwb/io/truth_json.h"
#include "imuwb/sim/simulator.h"

using namespace imuwb;

namespace {

sim::SimulatedSession rawTumble() {
    sim::SimulationSpec spec;
    spec.scenario = "tumble";
    spec.duration_s = 20.0;
    spec.sensor_profile = "raw";
    spec.seed = 11;
    return sim::simulate(spec);
}

calib::CalibrationProfile someProfile() {
    const auto s = rawTumble();
    sim::SimulationSpec spec;
    spec.scenario = "tumble";
    calib::CalibrationProfile p = io::truthProfile(spec, s.sensor, s.session);
    p.magnetometer->hard_iron_sigma_uT = Vec3(0.1, 0.2, 0.3);
    p.accelerometer->scale_sigma = Vec3::Constant(1e-4);
    return p;
}

// The message of the CalibrationFileError that parsing `text` throws.
QString parseError(const std::string& text) {
    try {
        io::parseCalibrationJson(text, "p.json");
    } catch (const io::CalibrationFileError& e) {
        return QString::fromStdString(e.what());
    }
    return "parsed without an error";
}

std::string withReplaced(std::string text, const std::string& from, const std::string& to) {
    const auto pos = text.find(from);
    if (pos == std::string::npos) qFatal("'%s' not in the text", from.c_str());
    return text.replace(pos, from.size(), to);
}

}  // namespace

class TestCalibrationProfile : public QObject {
    Q_OBJECT
  private slots:
    void jsonRoundTrip() {
        const calib::CalibrationProfile p = someProfile();
        QTemporaryDir dir;
        const std::string path = dir.filePath("p.json").toStdString();
        io::writeCalibrationProfile(p, path);
        const calib::CalibrationProfile r = io::readCalibrationProfile(path);
        QCOMPARE(r.board, p.board);
        QCOMPARE(r.source.samples, p.source.samples);
        QVERIFY(r.magnetometer->hard_iron_uT == p.magnetometer->hard_iron_uT);
        QVERIFY(r.magnetometer->hard_iron_sigma_uT == p.magnetometer->hard_iron_sigma_uT);
        QVERIFY(r.magnetometer->soft_iron == p.magnetometer->soft_iron);
        QVERIFY(r.accelerometer->misalignment_rad == p.accelerometer->misalignment_rad);
        QVERIFY(r.accelerometer->scale_sigma == p.accelerometer->scale_sigma);
        QVERIFY(r.gyroscope->bias_radps == p.gyroscope->bias_radps);
        QVERIFY(r.gyroscope->misalignment_rad == p.gyroscope->misalignment_rad);
        QVERIFY(r.gyroscope->misalignment_rad.norm() > 0.0);
        QVERIFY(r.magnetometer->alignment_rad == p.magnetometer->alignment_rad);
        QVERIFY(r.magnetometer->alignment_rad.norm() > 0.0);
        QVERIFY(r.gyroscope_noise->gm_beta_per_s == p.gyroscope_noise->gm_beta_per_s);
        QCOMPARE(io::formatCalibrationJson(r), io::formatCalibrationJson(p));
    }

    // Version 1 had w_cal = S^-1 (w_raw - b) and no alignment: it still reads, as K = 1 / S.
    void readsSchemaVersionOne() {
        const std::string v1 =
            "{\"schema\": \"imu-workbench-calibration\", \"schema_version\": 1, \"gyroscope\": "
            "{\"bias_radps\": {\"value\": [0.1, 0.2, 0.3], \"sigma\": [0, 0, 0]}, "
            "\"scale\": {\"value\": [1.25, 0.8, 1.0], \"sigma\": [0.0125, 0, 0]}}, "
            "\"magnetometer\": {\"hard_iron_uT\": {\"value\": [1, 2, 3], \"sigma\": [0, 0, 0]}, "
            "\"soft_iron\": {\"value\": [[1, 0, 0], [0, 1, 0], [0, 0, 1]], \"sigma\": [[0, 0, 0], "
            "[0, 0, 0], [0, 0, 0]]}, \"field_norm_uT\": {\"value\": 50, \"sigma\": 0}}}";
        const calib::CalibrationProfile p = io::parseCalibrationJson(v1, "v1.json");
        QVERIFY((p.gyroscope->scale - Vec3(0.8, 1.25, 1.0)).norm() < 1e-12);
        QVERIFY(std::abs(p.gyroscope->scale_sigma.x() - 0.0125 / (1.25 * 1.25)) < 1e-12);
        QVERIFY(p.gyroscope->misalignment_rad.isZero());
        QVERIFY(p.magnetometer->alignment_rad.isZero());
        // Version 2 requires the new fields.
        QVERIFY(parseError(withReplaced(v1, "\"schema_version\": 1", "\"schema_version\": 2"))
                    .contains("magnetometer.alignment_rad: is missing"));
    }

    void truthProfileUndoesTheSimulatedErrors() {
        // Raw readings corrected with the simulator's truth are the ideal readings plus noise.
        const auto s = rawTumble();
        sim::SimulationSpec spec;
        const calib::CalibrationProfile p = io::truthProfile(spec, s.sensor, s.session);
        for (std::size_t i = 0; i < s.session.samples.size(); i += 97) {
            const ImuSample c = calib::applyCalibration(p, s.session.samples[i]);
            const Quat& q = s.session.truth[i];
            QVERIFY((c.acc_mps2 - specificForceAtRest_mps2(q)).norm() < 0.2);
            QVERIFY((c.mag_uT - q.conjugate() * s.sensor.earth_field_ned_uT).norm() < 2.0);
        }
        const ImuSample raw = s.session.samples[0];
        QVERIFY((raw.mag_uT - s.session.truth[0].conjugate() * s.sensor.earth_field_ned_uT).norm() >
                20.0);
    }

    void rejectsBadFilesSayingWhere() {
        const std::string good = io::formatCalibrationJson(someProfile());
        QVERIFY(parseError("{ not json").contains("not valid JSON"));
        QVERIFY(parseError("[1, 2]").contains("must be an object"));
        QVERIFY(parseError(withReplaced(good, "imu-workbench-calibration", "other"))
                    .contains("schema: must be"));
        QVERIFY(parseError(withReplaced(good, "\"schema_version\": 2", "\"schema_version\": 7"))
                    .contains("not supported"));
        QVERIFY(parseError(withReplaced(good, "\"hard_iron_uT\"", "\"hard_iron\""))
                    .contains("magnetometer.hard_iron_uT: is missing"));
        const QString shape = parseError(withReplaced(good, "\"soft_iron\": {\n      \"value\": [",
                                                      "\"soft_iron\": {\n      \"value\": [[1],"));
        QVERIFY2(shape.contains("magnetometer.soft_iron.value"), qPrintable(shape));
        // A non-positive-definite soft iron matrix.
        calib::CalibrationProfile p = someProfile();
        p.magnetometer->soft_iron = -Eigen::Matrix3d::Identity();
        const std::string negative = io::calibrationToJson(p).dump();
        QVERIFY(
            parseError(negative).contains("p.json: magnetometer.soft_iron: not positive definite"));
        p = someProfile();
        p.accelerometer->scale.x() = 3.0;
        QVERIFY(parseError(io::calibrationToJson(p).dump()).contains("accelerometer.scale"));
        QVERIFY(parseError("{\"schema\": \"imu-workbench-calibration\", \"schema_version\": 1}")
                    .contains("no magnetometer"));
    }

    void refusesToWriteAnInvalidProfileAndKeepsTheOldFile() {
        QTemporaryDir dir;
        const std::string path = dir.filePath("p.json").toStdString();
        io::writeCalibrationProfile(someProfile(), path);
        const std::string before = io::readWholeFile(path);
        calib::CalibrationProfile bad = someProfile();
        bad.gyroscope->bias_radps.x() = std::numeric_limits<double>::quiet_NaN();
        QVERIFY_THROWS_EXCEPTION(std::invalid_argument, io::writeCalibrationProfile(bad, path));
        QCOMPARE(io::readWholeFile(path), before);
    }
};

QTEST_GUILESS_MAIN(TestCalibrationProfile)
#include "test_calibration_profile.moc"
