// SPDX-License-Identifier: GPL-3.0-or-later
#include <QTemporaryDir>
#include <QtTest>
#include <algorithm>
#include <cmath>
#include <cstring>

#include "imuwb/io/atomic_file.h"
#include "imuwb/io/session_csv.h"
#include "imuwb/sim/simulator.h"

using namespace imuwb;

namespace {

const char* kHeader =
    "t_s,acc_x_mps2,acc_y_mps2,acc_z_mps2,gyro_x_radps,gyro_y_radps,gyro_z_radps,mag_x_uT,"
    "mag_y_uT,mag_z_uT\n";

bool bitEqual(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// Parses `text` and returns the error, failing the test if it parses.
io::FileFormatError parseError(const std::string& text) {
    try {
        io::parseSessionCsv(text, "bad.csv");
    } catch (const io::FileFormatError& e) {
        return e;
    }
    return io::FileFormatError("", 0, 0, "parsed without an error");
}

}  // namespace

class TestSessionCsv : public QObject {
    Q_OBJECT
  private slots:
    void roundTripIsBitExact() {
        sim::SimulationSpec spec;
        spec.scenario = "tumble";
        spec.duration_s = 10.0;
        Session s = sim::simulate(spec).session;
        s.reference = s.truth;
        s.reference[5] = missingAttitude();
        s.scored.assign(s.samples.size(), 1);
        s.scored[3] = 0;
        s.samples[7].acc_mps2.x() = -0.0;
        s.samples[8].gyro_radps.y() = 5e-324;  // denormal
        QTemporaryDir dir;
        const std::string path = dir.filePath("s.csv").toStdString();
        io::writeSessionCsv(s, path);
        const Session r = io::readSessionCsv(path);
        QCOMPARE(r.metadata, s.metadata);
        QCOMPARE(r.samples.size(), s.samples.size());
        for (std::size_t i = 0; i < s.samples.size(); ++i) {
            const ImuSample &a = s.samples[i], &b = r.samples[i];
            QVERIFY(bitEqual(a.t_s, b.t_s));
            for (int k = 0; k < 3; ++k) {
                QVERIFY(bitEqual(a.acc_mps2(k), b.acc_mps2(k)));
                QVERIFY(bitEqual(a.gyro_radps(k), b.gyro_radps(k)));
                QVERIFY(bitEqual(a.mag_uT(k), b.mag_uT(k)));
                QVERIFY(bitEqual(s.true_gyro_bias_radps[i](k), r.true_gyro_bias_radps[i](k)));
            }
            for (int k = 0; k < 4; ++k)
                QVERIFY(bitEqual(s.truth[i].coeffs()(k), r.truth[i].coeffs()(k)));
            if (i != 5) {
                for (int k = 0; k < 4; ++k)
                    QVERIFY(bitEqual(s.reference[i].coeffs()(k), r.reference[i].coeffs()(k)));
            }
        }
        QVERIFY(isMissing(r.reference[5]));
        QCOMPARE(r.scored, s.scored);
        // Writing what was read gives the same bytes.
        QCOMPARE(io::formatSessionCsv(r), io::formatSessionCsv(s));
    }

    void readsMetadataAndCrlf() {
        const std::string text = std::string("# rate_hz: 100\r\n# board: test: v2\r\n") +
                                 "t_s,acc_x_mps2,acc_y_mps2,acc_z_mps2,gyro_x_radps,gyro_y_radps,"
                                 "gyro_z_radps,mag_x_uT,mag_y_uT,mag_z_uT\r\n" +
                                 "0,0,0,-9.8,0,0,0,20,0,40\r\n0.01,0,0,-9.8,0,0,0,20,0,40\r\n";
        const Session s = io::parseSessionCsv(text, "ok.csv");
        QCOMPARE(s.samples.size(), std::size_t(2));
        QCOMPARE(*s.findMetadata("board"), std::string("test: v2"));
        QCOMPARE(s.samples[1].t_s, 0.01);
    }

    // A recording learns some of what it is from the stream while it runs (an autopilot's
    // HEARTBEAT says its readings are corrected, after the first samples): metadata lines
    // between the rows are read as metadata, a later value replacing the earlier; a malformed one
    // is refused with its line.
    void readsMetadataBetweenTheRows() {
        std::string text =
            std::string("# board: b\n# source: live\n") + kHeader + "0,0,0,-9.8,0,0,0,20,0,40\n";
        io::appendSessionCsvMetadata(text, "magnetometer_logged_corrected_by", "first");
        text += "0.01,0,0,-9.8,0,0,0,20,0,40\n";
        io::appendSessionCsvMetadata(text, "magnetometer_logged_corrected_by", "the autopilot's");
        io::appendSessionCsvMetadata(text, "source", "live, then more");
        const Session s = io::parseSessionCsv(text, "late.csv");
        QCOMPARE(s.samples.size(), std::size_t(2));
        QCOMPARE(*s.findMetadata("magnetometer_logged_corrected_by"),
                 std::string("the autopilot's"));
        QCOMPARE(*s.findMetadata("source"), std::string("live, then more"));
        QCOMPARE(*s.findMetadata("board"), std::string("b"));
        QCOMPARE(s.metadata.size(), std::size_t(3));
        // Written again, the late values go into the header, where any reader takes them.
        const std::string again = io::formatSessionCsv(s);
        QVERIFY(again.find("# magnetometer_logged_corrected_by: the autopilot's\n") <
                again.find("t_s,"));
        QCOMPARE(io::parseSessionCsv(again, "again.csv").metadata, s.metadata);
        const auto e = parseError(std::string(kHeader) + "0,0,0,-9.8,0,0,0,20,0,40\n#nokey\n");
        QCOMPARE(e.line(), std::size_t(3));
        QVERIFY(e.reason().find("metadata") != std::string::npos);
        std::string out;
        QVERIFY_THROWS_EXCEPTION(std::invalid_argument,
                                 io::appendSessionCsvMetadata(out, "a:b", "v"));
        QVERIFY_THROWS_EXCEPTION(std::invalid_argument,
                                 io::appendSessionCsvMetadata(out, "k", "two\nlines"));
        QVERIFY_THROWS_EXCEPTION(std::invalid_argument, io::appendSessionCsvMetadata(out, "", "v"));
        QVERIFY(out.empty());
    }

    // Measured: a UTF-8 byte order mark gave "unknown column '\ufeff# rate_hz: 100'", CR-only
    // line ends "no header row". Both are read.
    void readsAByteOrderMarkAndCrOnlyLineEnds() {
        const std::string lf = std::string("# rate_hz: 100\n") +
                               "t_s,acc_x_mps2,acc_y_mps2,acc_z_mps2,gyro_x_radps,gyro_y_radps,"
                               "gyro_z_radps,mag_x_uT,mag_y_uT,mag_z_uT\n" +
                               "0,0,0,-9.8,0,0,0,20,0,40\n0.01,0,0,-9.8,0,0,0,20,0,40\n";
        std::string cr = lf;
        std::replace(cr.begin(), cr.end(), '\n', '\r');
        for (const std::string& text : {"\xEF\xBB\xBF" + lf, cr, "\xEF\xBB\xBF" + cr}) {
            const Session s = io::parseSessionCsv(text, "odd.csv");
            QCOMPARE(s.samples.size(), std::size_t(2));
            QCOMPARE(*s.findMetadata("rate_hz"), std::string("100"));
            QCOMPARE(s.samples[1].t_s, 0.01);
        }
    }

    // Issue 13, point 4: the IMU's temperature as an optional column, empty where not read,
    // refused outside -60..150 deg C with where and what.
    void temperatureColumnIsOptionalAndRanged() {
        const std::string header =
            std::string(kHeader).substr(0, std::strlen(kHeader) - 1) + ",temp_C\n";
        const Session s = io::parseSessionCsv(
            header + "0,0,0,-9.8,0,0,0,20,0,40,25.5\n0.01,0,0,-9.8,0,0,0,20,0,40,\n", "t.csv");
        QCOMPARE(s.samples[0].temp_C, 25.5);
        QVERIFY(!s.samples[1].hasTemperature());
        const Session again = io::parseSessionCsv(io::formatSessionCsv(s), "again.csv");
        QCOMPARE(again.samples[0].temp_C, 25.5);
        QVERIFY(!again.samples[1].hasTemperature());
        const Session none =
            io::parseSessionCsv(std::string(kHeader) + "0,0,0,-9.8,0,0,0,20,0,40\n", "n.csv");
        QVERIFY(io::formatSessionCsv(none).find("temp_C") == std::string::npos);
        const auto e = parseError(header + "0,0,0,-9.8,0,0,0,20,0,40,151\n");
        QCOMPARE(e.line(), std::size_t(2));
        QVERIFY2(e.reason().find("outside -60..150 deg C") != std::string::npos, e.what());
    }

    // Issue 14: a recording keeps the host's arrival time beside the board's clock.
    void hostTimeColumnRoundTripsAndNeverDecreases() {
        const std::string header =
            std::string(kHeader).substr(0, std::strlen(kHeader) - 1) + ",host_time_s\n";
        const Session s = io::parseSessionCsv(header +
                                                  "0,0,0,-9.8,0,0,0,20,0,40,0.5\n"
                                                  "0.01,0,0,-9.8,0,0,0,20,0,40,0.5\n"
                                                  "3.01,0,0,-9.8,0,0,0,20,0,40,3.5\n",
                                              "h.csv");
        QCOMPARE(s.host_time_s.size(), std::size_t{3});
        QCOMPARE(s.host_time_s[2], 3.5);
        const Session again = io::parseSessionCsv(io::formatSessionCsv(s), "again.csv");
        QCOMPARE(again.host_time_s, s.host_time_s);
        const auto e = parseError(header +
                                  "0,0,0,-9.8,0,0,0,20,0,40,0.5\n"
                                  "0.01,0,0,-9.8,0,0,0,20,0,40,0.4\n");
        QCOMPARE(e.line(), std::size_t(3));
        QVERIFY2(e.reason().find("host_time_s") != std::string::npos, e.what());
    }

    void rejectsMissingColumn() {
        const auto e = parseError(
            "t_s,acc_x_mps2,acc_y_mps2,acc_z_mps2,gyro_x_radps,gyro_y_radps,"
            "gyro_z_radps,mag_x_uT,mag_y_uT\n0,0,0,0,0,0,0,0,0\n");
        QCOMPARE(e.line(), std::size_t(1));
        QVERIFY(e.reason().find("missing column 'mag_z_uT'") != std::string::npos);
    }

    void rejectsNonNumber() {
        const auto e = parseError(std::string("# rate_hz: 100\n") + kHeader +
                                  "0,0,0,-9.8,0,0,0,20,0,40\n0.01,0,abc,-9.8,0,0,0,20,0,40\n");
        QCOMPARE(e.line(), std::size_t(4));
        QCOMPARE(e.column(), std::size_t(8));
        QVERIFY(e.reason().find("'acc_y_mps2'") != std::string::npos);
        QVERIFY(e.reason().find("not a number") != std::string::npos);
        QVERIFY(std::string(e.what()).rfind("bad.csv:4:8: ", 0) == 0);
    }

    void rejectsNaN() {
        const auto e = parseError(std::string(kHeader) + "0,0,0,-9.8,nan,0,0,20,0,40\n");
        QCOMPARE(e.line(), std::size_t(2));
        QVERIFY(e.reason().find("'gyro_x_radps'") != std::string::npos);
        QVERIFY(e.reason().find("not allowed") != std::string::npos);
        // A new user's walk: a sensor's NaN was told "(leave an attitude empty instead)", and
        // an empty sensor cell is refused as well. The hint is for the attitude columns only.
        QVERIFY2(e.reason().find("empty") == std::string::npos, e.reason().c_str());
        const auto inf = parseError(std::string(kHeader) + "0,0,0,-9.8,0,0,0,20,0,inf\n");
        QVERIFY(inf.reason().find("'mag_z_uT'") != std::string::npos);
        const auto attitude = parseError(
            "t_s,acc_x_mps2,acc_y_mps2,acc_z_mps2,gyro_x_radps,gyro_y_radps,gyro_z_radps,"
            "mag_x_uT,mag_y_uT,mag_z_uT,ref_qw,ref_qx,ref_qy,ref_qz\n"
            "0,0,0,-9.8,0,0,0,20,0,40,nan,0,0,0\n");
        QVERIFY2(attitude.reason().find("'ref_qw'") != std::string::npos &&
                     attitude.reason().find("leave it empty") != std::string::npos,
                 attitude.reason().c_str());
    }

    // A new user's walk: 1e300 in an accelerometer cell was read, and the calibration then said
    // "only 0 distinct still poses"; a 1e300 time was printed with its 300 digits. Every
    // column has a stated range now (imu_sample.h), and a number is shown as it was written.
    void rejectsReadingsBeyondAnySensorsRange() {
        const struct {
            const char* row;
            const char* column;
            const char* range;
            std::size_t at;
        } cases[] = {
            {"0,1e300,0,-9.8,0,0,0,20,0,40\n", "'acc_x_mps2'", "-4000..4000 m/s^2", 3},
            {"0,0,0,-9.8,0,-401,0,20,0,40\n", "'gyro_y_radps'", "-400..400 rad/s", 14},
            {"0,0,0,-9.8,0,0,0,20,0,-1e5\n", "'mag_z_uT'", "-10000..10000 uT", 23},
            {"1e300,0,0,-9.8,0,0,0,20,0,40\n", "'t_s'", "-1e+10..1e+10 s", 1},
        };
        for (const auto& c : cases) {
            const auto e = parseError(std::string(kHeader) + c.row);
            QCOMPARE(e.line(), std::size_t(2));
            QCOMPARE(e.column(), c.at);
            QVERIFY2(e.reason().find(c.column) != std::string::npos &&
                         e.reason().find(c.range) != std::string::npos,
                     e.reason().c_str());
            QVERIFY2(e.reason().size() < 160, e.reason().c_str());
        }
        // At the limits a reading is taken.
        QCOMPARE(imuwb::io::parseSessionCsv(
                     std::string(kHeader) + "0,4000,0,-9.8,0,0,400,20,0,-10000\n", "limits")
                     .samples.size(),
                 std::size_t(1));
        // A time that does not increase is shown short as well.
        const auto back = parseError(std::string(kHeader) +
                                     "1e9,0,0,-9.8,0,0,0,20,0,40\n1,0,0,-9.8,0,0,0,20,0,40\n");
        QVERIFY2(back.reason().find("1 s after 1e+09 s") != std::string::npos,
                 back.reason().c_str());
        // Nor is such a sample written, so that a file written is one that can be read.
        imuwb::Session session;
        imuwb::ImuSample garbage;
        garbage.acc_mps2 = imuwb::Vec3(0.0, 0.0, 1e30);
        session.samples.push_back(garbage);
        QVERIFY_THROWS_EXCEPTION(std::invalid_argument, imuwb::io::formatSessionCsv(session));
        // A NaN in any axis (a review: the range check let one in y or z through, and the
        // file written could not be read back).
        for (int axis = 0; axis < 3; ++axis)
            for (imuwb::Vec3 imuwb::ImuSample::*field :
                 {&imuwb::ImuSample::acc_mps2, &imuwb::ImuSample::gyro_radps,
                  &imuwb::ImuSample::mag_uT}) {
                imuwb::ImuSample nan_sample;
                (nan_sample.*field)(axis) = std::nan("");
                imuwb::Session with_nan;
                with_nan.samples.push_back(nan_sample);
                QVERIFY_THROWS_EXCEPTION(std::invalid_argument,
                                         imuwb::io::formatSessionCsv(with_nan));
            }
    }

    void rejectsWrongColumnCount() {
        auto e = parseError(std::string(kHeader) + "0,0,0,-9.8,0,0,0,20,0,40,7\n");
        QCOMPARE(e.line(), std::size_t(2));
        QVERIFY(e.reason().find("expected 10 fields, found 11") != std::string::npos);
        e = parseError(std::string(kHeader) + "0,0,0,-9.8,0,0,0,20,0\n");
        QVERIFY(e.reason().find("found 9") != std::string::npos);
    }

    void rejectsEmptyFile() {
        QVERIFY(parseError("").reason().find("empty file") != std::string::npos);
        QVERIFY(parseError("# rate_hz: 100\n").reason().find("no header") != std::string::npos);
        QVERIFY(parseError(kHeader).reason().find("no data rows") != std::string::npos);
    }

    void rejectsNonMonotonicTime() {
        const auto e = parseError(std::string(kHeader) + "0,0,0,-9.8,0,0,0,20,0,40\n" +
                                  "0.02,0,0,-9.8,0,0,0,20,0,40\n0.01,0,0,-9.8,0,0,0,20,0,40\n");
        QCOMPARE(e.line(), std::size_t(4));
        QCOMPARE(e.column(), std::size_t(1));
        QVERIFY(e.reason().find("time does not increase") != std::string::npos);
        const auto same = parseError(std::string(kHeader) + "0,0,0,-9.8,0,0,0,20,0,40\n" +
                                     "0,0,0,-9.8,0,0,0,20,0,40\n");
        QCOMPARE(same.line(), std::size_t(3));
    }

    void rejectsOtherMalformedInput() {
        QVERIFY(parseError(std::string("t_s,foo\n")).reason().find("unknown column 'foo'") !=
                std::string::npos);
        QVERIFY(parseError(std::string("#nokey\n") + kHeader).reason().find("metadata") !=
                std::string::npos);
        const std::string with_ref =
            std::string(kHeader).insert(std::strlen(kHeader) - 1, ",ref_qw,ref_qx,ref_qy,ref_qz");
        QVERIFY(parseError(with_ref + "0,0,0,-9.8,0,0,0,20,0,40,1,0,,0\n")
                    .reason()
                    .find("partly empty") != std::string::npos);
        QVERIFY(parseError(with_ref + "0,0,0,-9.8,0,0,0,20,0,40,2,0,0,0\n")
                    .reason()
                    .find("unit quaternion") != std::string::npos);
        QVERIFY(parseError(std::string(kHeader) + "0,0,0,,0,0,0,20,0,40\n")
                    .reason()
                    .find("empty field") != std::string::npos);
        QVERIFY(parseError(std::string("t_s,t_s\n")).reason().find("twice") != std::string::npos);
    }

    void failedWriteLeavesTheOldFile() {
        QTemporaryDir dir;
        const std::string path = dir.filePath("keep.csv").toStdString();
        io::writeFileAtomically(path, "old contents\n");
        Session bad;
        bad.samples.resize(2);
        bad.samples[1].t_s = 1.0;
        bad.samples[1].acc_mps2.x() = std::numeric_limits<double>::quiet_NaN();
        QVERIFY_THROWS_EXCEPTION(std::invalid_argument, io::writeSessionCsv(bad, path));
        QCOMPARE(io::readWholeFile(path), std::string("old contents\n"));
        // Nothing else was left in the folder.
        QCOMPARE(QDir(dir.path()).entryList(QDir::Files).size(), 1);
        QVERIFY_THROWS_EXCEPTION(
            std::runtime_error,
            io::writeFileAtomically(dir.filePath("no/such/dir/x").toStdString(), "x"));
    }
};

QTEST_GUILESS_MAIN(TestSessionCsv)
#include "test_session_csv.moc"
