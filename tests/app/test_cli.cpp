// SPDX-License-Identifier: GPL-3.0-or-later
// The CLI as a user runs it: a separate process, its exit codes and its output.
#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <QProcess>
#include <QRegularExpression>
#include <QTemporaryDir>
#include <QtTest>
#include <cctype>
#include <cmath>

#include "ardupilot_log.h"
#include "cli_run.h"
#include "imuwb/frames.h"
#include "imuwb/protocol/encoder.h"
#include "imuwb/sim/simulator.h"

using imuwb::test_support::cli;
using imuwb::test_support::Run;

namespace {
// `--json` output: one object per line (one per filter).
QList<QJsonObject> jsonLines(const QString& out) {
    QList<QJsonObject> objects;
    for (const QString& line : out.trimmed().split('\n'))
        objects.append(QJsonDocument::fromJson(line.toUtf8()).object());
    return objects;
}

// BROAD's fast combined trial (real readings, a magnetometer 11 ms late, a gyro 0.1-0.3 % slow).
const QString kBroadTrial21 =
    QString(IMUWB_SHARED_DIR) + "/datasets/broad/21_undisturbed_fast_combined.mat";

// `evaluate TRIAL --filter A,B --json`: exit 0 and one object per filter, or empty with what
// the run said in `said`.
QList<QJsonObject> evaluateTwoFiltersJson(const QString& trial, const QString& filters,
                                          QString& said) {
    const Run r = cli({"evaluate", trial, "--filter", filters, "--json"});
    const QList<QJsonObject> lines = jsonLines(r.out);
    said = QString("exit %1: %2 %3").arg(r.code).arg(r.out, r.err);
    if (r.code != 0 || lines.size() != 2) return {};
    return lines;
}
// `export PROFILE --format FORMAT --accept-failed -o OUT` refuses (exit 1), saying `why`, and
// writes nothing: the gate flag does not take a residual fitted to a log.
void expectExportRefused(const QString& profile, const char* format, const QString& out,
                         const char* why) {
    const Run r = cli({"export", profile, "--format", format, "--accept-failed", "-o", out});
    QCOMPARE(r.code, 1);
    QVERIFY2(r.err.contains(why), qPrintable(r.err));
    QVERIFY(!QFile::exists(out));
}

bool writeBytes(const QString& path, const imuwb::test::Bytes& bytes, std::size_t n) {
    QFile f(path);
    return f.open(QIODevice::WriteOnly) &&
           f.write(reinterpret_cast<const char*>(bytes.data()), static_cast<qint64>(n)) ==
               static_cast<qint64>(n);
}

}  // namespace

class TestCli : public QObject {
    Q_OBJECT
  private slots:
    void simulateEstimateEvaluate() {
        QTemporaryDir dir;
        const QString session = dir.filePath("tumble.csv");
        Run r = cli(
            {"simulate", "--scenario", "tumble", "--duration", "20", "--seed", "4", "-o", session});
        QCOMPARE(r.code, 0);
        QVERIFY(QFile::exists(session));
        QVERIFY(QFile::exists(dir.filePath("tumble.truth.json")));
        QFile truth(dir.filePath("tumble.truth.json"));
        QVERIFY(truth.open(QIODevice::ReadOnly));
        const QJsonObject t = QJsonDocument::fromJson(truth.readAll()).object();
        QCOMPARE(t["schema"].toString(), QString("imu-workbench-calibration"));
        QCOMPARE(t["simulation"].toObject()["scenario"].toString(), QString("tumble"));
        QVERIFY(t["simulation"].toObject()["gyro_gauss_markov"].toObject().contains("beta_per_s"));
        QVERIFY(t["gyroscope"].toObject().contains("bias_radps"));

        r = cli({"estimate", session, "--filter", "paper", "-o", dir.filePath("est.csv")});
        QCOMPARE(r.code, 0);
        QFile est(dir.filePath("est.csv"));
        QVERIFY(est.open(QIODevice::ReadOnly));
        QCOMPARE(est.readAll().count('\n'), 4 + 2001);

        r = cli({"evaluate", session, "--filter", "robust", "--json"});
        QCOMPARE(r.code, 0);
        const QJsonObject j = QJsonDocument::fromJson(r.out.toUtf8()).object();
        for (const char* key :
             {"total_rmse_deg", "heading_rmse_deg", "inclination_rmse_deg", "inclination_p99_deg",
              "inclination_max_deg", "samples", "rejected", "samples_per_second"})
            QVERIFY2(j.contains(key), key);
        QCOMPARE(j["samples"].toInt(), 2001);
        QVERIFY(j["total_rmse_deg"].toDouble() > 0.0);
        // A calibrated board tumbling slowly for 20 s with a turn-on gyro bias of about
        // 0.5 deg/s (gyro-only integration drifts by 7 deg on this seed). The robust filter
        // expects 0.3 deg/s (filter_factory.cpp: a larger prior taught wrong biases on a real
        // vibrating flight) and learns it within 2.5 deg.
        QVERIFY2(j["total_rmse_deg"].toDouble() < 2.5, qPrintable(r.out));
    }

    void calibrationProfileCorrectsARawBoard() {
        QTemporaryDir dir;
        const QString session = dir.filePath("raw.csv");
        QCOMPARE(cli({"simulate", "--scenario", "tumble", "--sensor", "raw", "--duration", "60",
                      "--seed", "7", "-o", session})
                     .code,
                 0);
        auto total = [&](const QStringList& extra) {
            const Run r =
                cli(QStringList{"evaluate", session, "--filter", "paper", "--json"} + extra);
            if (r.code != 0) qWarning("%s", qPrintable(r.err));
            return QJsonDocument::fromJson(r.out.toUtf8()).object()["total_rmse_deg"].toDouble();
        };
        const double raw = total({});
        const double calibrated = total({"--calibration", dir.filePath("raw.truth.json")});
        QVERIFY2(raw > 10.0, qPrintable(QString::number(raw)));
        QVERIFY2(calibrated < 0.5, qPrintable(QString::number(calibrated)));
        // The truth's noise model as the EKF's process noise.
        const double with_noise =
            total({"--calibration", dir.filePath("raw.truth.json"), "--gyro-noise-from-profile"});
        QVERIFY2(with_noise > 0.0 && with_noise < 0.5, qPrintable(QString::number(with_noise)));
        const Run no_profile = cli({"evaluate", session, "--gyro-noise-from-profile"});
        QCOMPARE(no_profile.code, 2);
        QVERIFY2(no_profile.err.contains("needs --calibration"), qPrintable(no_profile.err));
        QFile bad(dir.filePath("bad.json"));
        QVERIFY(bad.open(QIODevice::WriteOnly));
        bad.write(
            "{\"schema\": \"imu-workbench-calibration\", \"schema_version\": 1, \"gyroscope\": "
            "{}}");
        bad.close();
        const Run r = cli({"evaluate", session, "--calibration", bad.fileName()});
        QCOMPARE(r.code, 1);
        QVERIFY2(r.err.contains("gyroscope.bias_radps: is missing"), qPrintable(r.err));
    }

    void calibrateMagnetometerWritesAUsableProfile() {
        QTemporaryDir dir;
        const QString session = dir.filePath("raw.csv");
        QCOMPARE(cli({"simulate", "--scenario", "tumble", "--sensor", "raw", "--seed", "3", "-o",
                      session})
                     .code,
                 0);
        const QString profile = dir.filePath("mag.json");
        Run r = cli({"calibrate", "mag", session, "-o", profile, "--json"});
        QCOMPARE(r.code, 0);
        const QJsonObject j = QJsonDocument::fromJson(r.out.toUtf8()).object();
        QVERIFY(j["passed"].toBool());
        const QJsonObject mq = j["quality"].toObject()["magnetometer"].toObject();
        QVERIFY(mq["passed"].toBool());
        QVERIFY(mq["residual_rms_pct_field"].toDouble() < 1.0);
        QFile f(profile);
        QVERIFY(f.open(QIODevice::ReadOnly));
        const QJsonObject p = QJsonDocument::fromJson(f.readAll()).object();
        QCOMPARE(p["schema"].toString(), QString("imu-workbench-calibration"));
        QVERIFY(p["magnetometer"].toObject()["hard_iron_uT"].toObject().contains("sigma"));
        QVERIFY(p["quality"].toObject().contains("magnetometer"));
        // The profile loads and corrects the stream.
        r = cli({"evaluate", session, "--filter", "robust", "--calibration", profile, "--json"});
        QCOMPARE(r.code, 0);
        // Gyro bias from a still recording.
        const QString bench = dir.filePath("bench.csv");
        QCOMPARE(cli({"simulate", "--scenario", "static", "--duration", "30", "--seed", "2", "-o",
                      bench})
                     .code,
                 0);
        r = cli({"calibrate", "gyro", bench, "-o", dir.filePath("gyro.json"), "--json"});
        QCOMPARE(r.code, 0);
        QFile truth(dir.filePath("bench.truth.json"));
        QVERIFY(truth.open(QIODevice::ReadOnly));
        const QJsonArray true_bias = QJsonDocument::fromJson(truth.readAll())
                                         .object()["gyroscope"]
                                         .toObject()["bias_radps"]
                                         .toObject()["value"]
                                         .toArray();
        QFile gyro(dir.filePath("gyro.json"));
        QVERIFY(gyro.open(QIODevice::ReadOnly));
        const QJsonArray fit_bias = QJsonDocument::fromJson(gyro.readAll())
                                        .object()["gyroscope"]
                                        .toObject()["bias_radps"]
                                        .toObject()["value"]
                                        .toArray();
        for (int i = 0; i < 3; ++i)  // within 0.01 deg/s (the Gauss-Markov drift is 0.02 deg/s)
            QVERIFY2(std::abs(fit_bias[i].toDouble() - true_bias[i].toDouble()) < 1.75e-4,
                     qPrintable(QString::number(i)));
        // A static board is refused with the reason, and nothing is written.
        const QString still = dir.filePath("still.csv");
        QCOMPARE(cli({"simulate", "--scenario", "static", "--duration", "10", "-o", still}).code,
                 0);
        r = cli({"calibrate", "mag", still, "-o", dir.filePath("none.json")});
        QCOMPARE(r.code, 1);
        QVERIFY2(r.err.contains("all orientations"), qPrintable(r.err));
        QVERIFY(!QFile::exists(dir.filePath("none.json")));
        QCOMPARE(cli({"calibrate", "compass", session, "-o", profile}).code, 2);
        // A tumble has one still pose (the start): the accelerometer fit is refused.
        r = cli({"calibrate", "accel", session, "-o", dir.filePath("acc.json")});
        QCOMPARE(r.code, 1);
        QVERIFY2(r.err.contains("distinct still pose"), qPrintable(r.err));
    }

    // The bench workflow: accelerometer and gyro from still poses, magnetometer from a tumble
    // with the accelerometer's profile as the base, then the result against the simulator's
    // truth with `compare --json`, and the exports.
    void calibrateABoardAndCompareWithTheTruth() {
        QTemporaryDir dir;
        const QString six = dir.filePath("six.csv"), tumble = dir.filePath("tumble.csv");
        for (const auto& [scenario, path] : {std::pair{"six-pose", six}, {"tumble", tumble}})
            QCOMPARE(cli({"simulate", "--scenario", scenario, "--sensor", "raw", "--seed", "2",
                          "-o", path})
                         .code,
                     0);
        const QString acc = dir.filePath("acc.json"), gyro = dir.filePath("gyro.json"),
                      board = dir.filePath("board.json");
        QCOMPARE(cli({"calibrate", "accel", six, "-o", acc}).code, 0);
        Run r = cli({"calibrate", "gyro", six, "--calibration", acc, "-o", gyro, "--json"});
        QCOMPARE(r.code, 0);
        const QJsonObject gq = QJsonDocument::fromJson(r.out.toUtf8())
                                   .object()["quality"]
                                   .toObject()["gyroscope"]
                                   .toObject()["scale_misalignment"]
                                   .toObject();
        QCOMPARE(gq["transitions"].toInt(), 13);
        r = cli({"calibrate", "mag", tumble, "--calibration", gyro, "-o", board});
        QCOMPARE(r.code, 0);
        QVERIFY2(r.out.contains("alignment to the accelerometer"), qPrintable(r.out));

        r = cli({"compare", board, dir.filePath("six.truth.json"), "--json"});
        QCOMPARE(r.code, 0);
        const QJsonObject c = QJsonDocument::fromJson(r.out.toUtf8()).object();
        const std::pair<const char*, double> limits[] = {
            {"mag_hard_iron_err_pct_field", 0.3},
            {"mag_soft_iron_max_err_pct", 0.3},
            {"accel_bias_max_err_mg", 1.0},
            {"accel_scale_max_err_pct", 0.05},
            {"accel_misalignment_max_err_deg", 0.05},
            {"gyro_scale_max_err_pct", 0.05},
            {"gyro_misalignment_max_err_deg", 0.05},
            {"mag_heading_err_rms_deg", 0.5},
            // The truth's bias is the session's mean of the drifting bias, what a fit over the
            // session estimates; it was the bias at t = 0, and the drift read as a 0.016 deg/s
            // error (a new user's walk).
            {"gyro_bias_max_err_dps", 0.004}};
        for (const auto& [key, limit] : limits) {
            QVERIFY2(c.contains(key), key);
            QVERIFY2(c[key].toDouble() < limit,
                     qPrintable(QString("%1 = %2").arg(key).arg(c[key].toDouble())));
        }
        // No noise model without a long still stretch: its keys are absent, not made up.
        QVERIFY(!c.contains("gyro_beta_max_err_pct"));

        r = cli({"compare", board, board});
        QCOMPARE(r.code, 0);
        QVERIFY2(r.out.contains("heading error RMS"), qPrintable(r.out));

        const QString packet = dir.filePath("cal.bin");
        QCOMPARE(cli({"export", board, "--format", "motioncal", "-o", packet}).code, 0);
        QCOMPARE(QFileInfo(packet).size(), 68);
        r = cli({"export", board, "--format", "ardupilot", "-o", dir.filePath("p.param")});
        QCOMPARE(r.code, 0);
        // What ArduPilot cannot hold is said on the terminal, not only in the file's comments.
        QVERIFY2(r.out.contains("note: not exported: the gyro's scale error") &&
                     r.out.contains("note: not exported: the accelerometer's misalignment"),
                 qPrintable(r.out));
        QCOMPARE(cli({"export", board, "--format", "c-header", "-o", dir.filePath("cal.h")}).code,
                 0);
        QCOMPARE(cli({"export", board, "--format", "excel", "-o", dir.filePath("x")}).code, 2);
        // A profile without a magnetometer cannot become a MotionCal packet.
        r = cli({"export", acc, "--format", "motioncal", "-o", dir.filePath("none.bin")});
        QCOMPARE(r.code, 1);
        QVERIFY(!QFile::exists(dir.filePath("none.bin")));
    }

    // Issue 13, point 5: a sensor mounted upside down (a Z-up board, roll 180). Calibrated as
    // it reads, its bias lands in the wrong axes; with --board-rotation it is in the body's,
    // the profile remembers the rotation, estimate applies it, and a contradicting rotation
    // is refused.
    void boardRotationTurnsTheSensorIntoTheBody() {
        QTemporaryDir dir;
        const QString six = dir.filePath("six.csv");
        QCOMPARE(cli({"simulate", "--scenario", "six-pose", "--sensor", "raw", "--board-rotation",
                      "px4:8", "-o", six})
                     .code,
                 0);
        const QString plain = dir.filePath("plain.json"), turned = dir.filePath("turned.json");
        QCOMPARE(cli({"calibrate", "accel", six, "-o", plain}).code, 0);
        QCOMPARE(cli({"calibrate", "accel", six, "--board-rotation", "px4:8", "-o", turned}).code,
                 0);
        auto biasError = [&](const QString& profile) {
            const Run r = cli({"compare", profile, dir.filePath("six.truth.json"), "--json"});
            return QJsonDocument::fromJson(r.out.toUtf8())
                .object()["accel_bias_max_err_mg"]
                .toDouble();
        };
        QVERIFY2(biasError(plain) > 10.0, qPrintable(QString::number(biasError(plain))));
        QVERIFY2(biasError(turned) < 1.0, qPrintable(QString::number(biasError(turned))));
        QFile f(turned);
        QVERIFY(f.open(QIODevice::ReadOnly));
        const QJsonObject rotation =
            QJsonDocument::fromJson(f.readAll()).object()["board_rotation"].toObject();
        QCOMPARE(rotation["spec"].toString(), QString("px4:8"));
        Run r = cli({"estimate", six, "--calibration", turned, "-o", dir.filePath("e.csv")});
        QCOMPARE(r.code, 0);
        QVERIFY2(r.out.contains("board rotation px4:8 (roll 180)"), qPrintable(r.out));
        r = cli({"estimate", six, "--calibration", turned, "--board-rotation", "px4:2", "-o",
                 dir.filePath("x.csv")});
        QCOMPARE(r.code, 2);
        QVERIFY2(r.err.contains("contradicts the profile's 'px4:8'"), qPrintable(r.err));
        QVERIFY(!QFile::exists(dir.filePath("x.csv")));
        r = cli({"calibrate", "accel", six, "--board-rotation", "px4:99", "-o",
                 dir.filePath("y.json")});
        QCOMPARE(r.code, 2);
        QVERIFY2(r.err.contains("outside 0..47"), qPrintable(r.err));
    }

    // A PX4 log as a session: info, evaluate against the simulator's truth with PX4's own
    // estimate as a row, convert; a file that is not ULog is an error saying so.
    void flightLogsAreSessions() {
        const QString log = QString(IMUWB_SHARED_DIR) +
                            "/datasets/px4-ulog/sample_logging_tagged_and_default_params.ulg";
        Run r = cli({"info", log});
        QCOMPARE(r.code, 0);
        QVERIFY(r.out.contains("vehicle_attitude_groundtruth"));
        QVERIFY(r.out.contains("CAL_MAG0"));
        // Device ids are int32 parameters (bus, address, type): printed as 1.31099e+06 they
        // could not be matched to a sensor.
        QVERIFY2(QRegularExpression("CAL_ACC0_ID +1310988\n").match(r.out).hasMatch(),
                 qPrintable(r.out));
        // ... each in the type the log states: a float scale of 1 was printed as an integer,
        // and written to the profile as the JSON integer 1.
        QVERIFY2(QRegularExpression("CAL_ACC0_XSCALE +1\\.0\n").match(r.out).hasMatch(),
                 qPrintable(r.out));
        {
            QTemporaryDir fit_dir;
            const QString profile = fit_dir.filePath("board.json");
            // The log's board stands still: its gyro's noise is what can be fitted.
            const Run fit = cli({"calibrate", "gyro", log, "-o", profile});
            QVERIFY2(fit.code == 0, qPrintable(fit.err));
            QFile written(profile);
            QVERIFY(written.open(QIODevice::ReadOnly));
            // As written (a JSON reader may take either for a double).
            const QString text = QString::fromUtf8(written.readAll());
            QVERIFY2(QRegularExpression("\"CAL_ACC0_ID\": 1310988[,\n]").match(text).hasMatch(),
                     qPrintable(text));
            QVERIFY2(QRegularExpression("\"CAL_ACC0_XSCALE\": 1\\.0[,\n]").match(text).hasMatch(),
                     qPrintable(text));
        }
        r = cli({"evaluate", log, "--filter", "robust,paper", "--reference", "truth", "--json"});
        QCOMPARE(r.code, 0);
        const QList<QJsonObject> lines = jsonLines(r.out);
        QCOMPARE(lines.size(), 3);
        const QJsonObject& autopilot = lines[2];
        QCOMPARE(autopilot["filter"].toString(), QString("autopilot"));
        QVERIFY(autopilot["total_rmse_deg"].toDouble() < 1.0);
        const QJsonObject& robust = lines[0];
        QVERIFY(robust["total_rmse_deg"].toDouble() < 1.0);
        QTemporaryDir dir;
        QCOMPARE(cli({"convert", log, "-o", dir.filePath("px4.csv")}).code, 0);
        QFile csv(dir.filePath("px4.csv"));
        QVERIFY(csv.open(QIODevice::ReadOnly));
        QVERIFY(csv.readLine().startsWith("# source: PX4 ULog"));
        QFile fake(dir.filePath("fake.ulg"));
        QVERIFY(fake.open(QIODevice::WriteOnly));
        fake.write("t_s,acc_x\n");
        fake.close();
        r = cli({"info", fake.fileName()});
        QCOMPARE(r.code, 1);
        QVERIFY2(r.err.contains("not a ULog file"), qPrintable(r.err));
    }

    // An ArduPilot DataFlash log, named as an autopilot's SD card names it (00000042.BIN), as
    // a session: info with its messages, vehicle and stored calibration; evaluate against its
    // ATT with the gyro's row; convert; calibrate keeping the log's own INS_/COMPASS_ values.
    // Before, every command refused it ("unsupported input '.bin'").
    void anArduPilotLogIsASession() {
        imuwb::sim::SimulationSpec spec;
        spec.scenario = "static";
        spec.rate_hz = 200.0;
        spec.seed = 5;
        const imuwb::Session still = imuwb::sim::simulate(spec).session;
        const imuwb::test::Bytes bytes =
            imuwb::test::arduPilotLog(still, {{"INS_ACCOFFS_X", 0.25},
                                              {"COMPASS_OFS_Y", -112.0},
                                              {"PILOT_SPEED_UP", 250.0},
                                              {"INS_GYROFFS_X", 0.0035},
                                              {"INS_GYROFFS_Y", 0.0}});
        QTemporaryDir dir;
        const QString log = dir.filePath("00000042.BIN");
        QVERIFY(writeBytes(log, bytes, bytes.size()));
        Run r = cli({"info", log});
        QVERIFY2(r.code == 0, qPrintable(r.err));
        QVERIFY2(r.out.contains("ArduPilot DataFlash log"), qPrintable(r.out));
        QVERIFY2(r.out.contains("ArduCopter V4.5.7"), qPrintable(r.out));
        QVERIFY2(QRegularExpression("IMU +\\d+ +1 +200\\.0\n").match(r.out).hasMatch(),
                 qPrintable(r.out));
        QVERIFY2(QRegularExpression("INS_ACCOFFS_X +0\\.25\n").match(r.out).hasMatch(),
                 qPrintable(r.out));
        QVERIFY2(!r.out.contains("PILOT_SPEED_UP"), qPrintable(r.out));
        QVERIFY2(r.out.contains("as a session"), qPrintable(r.out));
        r = cli({"evaluate", log, "--filter", "robust", "--json"});
        QVERIFY2(r.code == 0, qPrintable(r.err));
        const QList<QJsonObject> lines = jsonLines(r.out);
        QCOMPARE(lines.size(), 2);  // robust and the gyro alone
        QCOMPARE(lines[0]["reference"].toString(), QString("reference"));
        QVERIFY2(lines[0]["inclination_rmse_deg"].toDouble() < 0.5, qPrintable(r.out));
        QCOMPARE(lines[1]["filter"].toString(), QString("gyro"));
        QCOMPARE(cli({"convert", log, "-o", dir.filePath("ap.csv")}).code, 0);
        QFile csv(dir.filePath("ap.csv"));
        QVERIFY(csv.open(QIODevice::ReadOnly));
        QVERIFY(csv.readLine().startsWith("# source: ArduPilot DataFlash log"));
        const QString profile = dir.filePath("board.json");
        r = cli({"calibrate", "gyro", log, "-o", profile});
        QVERIFY2(r.code == 0, qPrintable(r.err));
        QFile written(profile);
        QVERIFY(written.open(QIODevice::ReadOnly));
        const QJsonObject stored = QJsonDocument::fromJson(written.readAll())
                                       .object()["quality"]
                                       .toObject()["board_stored_calibration"]
                                       .toObject();
        QCOMPARE(stored["INS_ACCOFFS_X"].toDouble(), 0.25);
        QCOMPARE(stored["COMPASS_OFS_Y"].toDouble(), -112.0);
        QVERIFY(!stored.contains("PILOT_SPEED_UP"));
        // ArduPilot logs its IMU corrected by INS_GYROFFS: the gyro fitted here is what is left
        // on top of those offsets. Said at the fit; as the board's parameters (or a header) it
        // would replace them, so export refuses it and writes nothing. Before, it wrote the
        // residual as INS_GYROFFS-free parameters without a word.
        QVERIFY2(r.err.contains("logged corrected by the board's stored calibration "
                                "(INS_GYROFFS_X=0.0035)"),
                 qPrintable(r.err));
        for (const char* format : {"ardupilot", "px4", "c-header"}) {
            const QString exported = dir.filePath(QString("board.") + format);
            const Run e = cli({"export", profile, "--format", format, "-o", exported});
            QCOMPARE(e.code, 1);
            QVERIFY2(e.err.contains("gyroscope was fitted to readings the board's stored "
                                    "calibration had already corrected") &&
                         e.err.contains("INS_GYROFFS_X=0.0035"),
                     qPrintable(e.err));
            QVERIFY(!QFile::exists(exported));
        }
        // Cut inside a message (the power went while it was written): read, and said.
        const QString cut = dir.filePath("00000043.BIN");
        QVERIFY(writeBytes(cut, bytes, bytes.size() - 7));
        r = cli({"convert", cut, "-o", dir.filePath("cut.csv")});
        QVERIFY2(r.code == 0, qPrintable(r.err));
        QVERIFY2(r.err.contains("damaged") && r.err.contains("ends inside a message"),
                 qPrintable(r.err));
        r = cli({"info", cut});
        QVERIFY2(r.out.contains("damage at byte"), qPrintable(r.out));
        // Not DataFlash at all: refused, saying what it is not.
        QFile fake(dir.filePath("fake.bin"));
        QVERIFY(fake.open(QIODevice::WriteOnly));
        fake.write(QByteArray(3000, 'x'));
        fake.close();
        r = cli({"convert", fake.fileName(), "-o", dir.filePath("fake.csv")});
        QCOMPARE(r.code, 1);
        QVERIFY2(r.err.contains("not an ArduPilot DataFlash log"), qPrintable(r.err));
        QVERIFY(!QFile::exists(dir.filePath("fake.csv")));
    }

    // A magnetometer fitted to an ArduPilot log whose MAG was logged corrected by COMPASS_OFS
    // is a residual: neither export (MotionCal's packet) nor send-calibration may put it on a
    // board. Refused before the port is opened, nothing written.
    void aResidualFromALogIsNotSentToTheBoard() {
        imuwb::sim::SimulationSpec spec;
        spec.scenario = "tumble";
        spec.rate_hz = 100.0;
        spec.seed = 6;
        const imuwb::test::Bytes bytes = imuwb::test::arduPilotLog(
            imuwb::sim::simulate(spec).session, {{"COMPASS_OFS_X", 50.0}});
        QTemporaryDir dir;
        const QString log = dir.filePath("00000044.BIN");
        QVERIFY(writeBytes(log, bytes, bytes.size()));
        const QString profile = dir.filePath("mag.json");
        Run r = cli({"calibrate", "mag", log, "-o", profile});
        QVERIFY2(QFile::exists(profile), qPrintable(r.err));
        QVERIFY2(r.err.contains("magnetometer readings were logged corrected") &&
                     r.err.contains("COMPASS_OFS_X=50"),
                 qPrintable(r.err));
        expectExportRefused(profile, "motioncal", dir.filePath("p.bin"),
                            "magnetometer was fitted to readings the board's stored calibration "
                            "had already corrected");
        if (QTest::currentTestFailed()) return;
        r = cli({"send-calibration", profile, "--port", dir.filePath("no-such-port"),
                 "--accept-failed"});
        QCOMPARE(r.code, 1);
        QVERIFY2(r.err.contains("magnetometer was fitted to readings the board's stored "
                                "calibration had already corrected"),
                 qPrintable(r.err));
        // The flag goes with its section: a gyro fitted on top from a raw session keeps the
        // magnetometer's; the magnetometer fitted again from a raw session clears it.
        const QString raw_still = dir.filePath("still.csv"), raw_tumble = dir.filePath("t.csv");
        QCOMPARE(cli({"simulate", "--scenario", "static", "--seed", "7", "-o", raw_still}).code, 0);
        QCOMPARE(cli({"simulate", "--scenario", "tumble", "--seed", "7", "-o", raw_tumble}).code,
                 0);
        QCOMPARE(cli({"calibrate", "gyro", raw_still, "-o", profile}).code, 0);
        expectExportRefused(profile, "motioncal", dir.filePath("p.bin"),
                            "magnetometer was fitted to readings the board's stored calibration");
        if (QTest::currentTestFailed()) return;
        r = cli({"calibrate", "mag", raw_tumble, "-o", profile});
        QVERIFY2(r.code == 0, qPrintable(r.err));
        r = cli({"export", profile, "--format", "motioncal", "-o", dir.filePath("p.bin")});
        QVERIFY2(r.code == 0, qPrintable(r.err));
        // Converted to a session file first, what corrected the readings goes with them.
        const QString converted = dir.filePath("converted.csv");
        QCOMPARE(cli({"convert", log, "-o", converted}).code, 0);
        const QString from_csv = dir.filePath("from_csv.json");
        r = cli({"calibrate", "mag", converted, "-o", from_csv});
        QVERIFY2(r.err.contains("magnetometer readings were logged corrected") &&
                     r.err.contains("COMPASS_OFS_X=50"),
                 qPrintable(r.err));
        expectExportRefused(
            from_csv, "motioncal", dir.filePath("q.bin"),
            "was fitted to readings the board's stored calibration had already corrected");
        if (QTest::currentTestFailed()) return;
        // A log whose stored calibration is the identity corrected nothing: its fit is the
        // board's, converted or not.
        const imuwb::test::Bytes clean_bytes = imuwb::test::arduPilotLog(
            imuwb::sim::simulate(spec).session, {{"COMPASS_OFS_X", 0.0}, {"COMPASS_DIA_X", 1.0}});
        const QString clean_log = dir.filePath("00000046.BIN"),
                      clean_csv = dir.filePath("clean.csv");
        QVERIFY(writeBytes(clean_log, clean_bytes, clean_bytes.size()));
        QCOMPARE(cli({"convert", clean_log, "-o", clean_csv}).code, 0);
        for (const QString& input : {clean_log, clean_csv}) {
            r = cli({"calibrate", "mag", input, "-o", dir.filePath("clean.json")});
            QVERIFY2(r.code == 0 && !r.err.contains("logged corrected"), qPrintable(r.err));
            r = cli({"export", dir.filePath("clean.json"), "--format", "motioncal", "-o",
                     dir.filePath("clean.bin")});
            QVERIFY2(r.code == 0, qPrintable(input + ": " + r.err));
        }
        // A session file converted by an older workbench has the log's source and nothing
        // about its corrections: taken as corrected.
        QFile csv(converted);
        QVERIFY(csv.open(QIODevice::ReadOnly));
        QByteArray legacy;
        for (const QByteArray& line : csv.readAll().split('\n'))
            if (!line.contains("_logged_corrected_by")) legacy += line + '\n';
        csv.close();
        const QString legacy_csv = dir.filePath("legacy.csv");
        QVERIFY(writeBytes(legacy_csv, imuwb::test::Bytes(legacy.begin(), legacy.end()),
                           static_cast<std::size_t>(legacy.size())));
        r = cli({"calibrate", "mag", legacy_csv, "-o", dir.filePath("legacy.json")});
        QVERIFY2(r.err.contains("it was converted from"), qPrintable(r.err));
        expectExportRefused(
            dir.filePath("legacy.json"), "motioncal", dir.filePath("l.bin"),
            "was fitted to readings the board's stored calibration had already corrected");
        if (QTest::currentTestFailed()) return;
        // A MAVLink telemetry log: the autopilot sent its IMU corrected, and the log holds no
        // parameters to say by what.
        imuwb::sim::SimulationSpec tumble;
        tumble.scenario = "tumble";
        tumble.seed = 8;
        QByteArray tlog;
        std::uint32_t sequence = 0;
        for (const imuwb::ImuSample& x : imuwb::sim::simulate(tumble).session.samples) {
            imuwb::protocol::WireSample wire;
            wire.sample = x;
            wire.sequence = sequence++;
            const auto us = static_cast<std::uint64_t>(1.7e15 + x.t_s * 1e6);
            for (int i = 7; i >= 0; --i) tlog.append(static_cast<char>(us >> (8 * i)));
            const auto frame = imuwb::protocol::encodeSample("mavlink", wire);
            tlog.append(reinterpret_cast<const char*>(frame.data()),
                        static_cast<qsizetype>(frame.size()));
        }
        const QString tlog_path = dir.filePath("flight.tlog");
        {
            QFile f(tlog_path);
            QVERIFY(f.open(QIODevice::WriteOnly) && f.write(tlog) == tlog.size());
        }
        const QString from_tlog = dir.filePath("from_tlog.json");
        r = cli({"calibrate", "mag", tlog_path, "-o", from_tlog});
        QVERIFY2(QFile::exists(from_tlog), qPrintable(r.err));
        QVERIFY2(r.err.contains("a telemetry log does not carry it"), qPrintable(r.err));
        expectExportRefused(
            from_tlog, "ardupilot", dir.filePath("t.param"),
            "was fitted to readings the board's stored calibration had already corrected");
        if (QTest::currentTestFailed()) return;
        // The thermal curves from a log whose IMU ArduPilot corrected by INS_GYROFFS: written
        // to the board they would take the offsets' place.
        imuwb::sim::SimulationSpec soak;
        soak.scenario = "thermal-soak";
        soak.seed = 9;
        const imuwb::test::Bytes soaked = imuwb::test::arduPilotLog(
            imuwb::sim::simulate(soak).session, {{"INS_GYROFFS_Z", -0.004}});
        const QString soak_log = dir.filePath("00000045.BIN");
        QVERIFY(writeBytes(soak_log, soaked, soaked.size()));
        const QString thermal = dir.filePath("thermal.json");
        r = cli({"calibrate", "thermal", soak_log, "-o", thermal});
        QVERIFY2(r.code == 0, qPrintable(r.err));
        QVERIFY2(r.err.contains("its gyroscope and accelerometer readings were logged corrected") &&
                     r.err.contains("INS_GYROFFS_Z=-0.004"),
                 qPrintable(r.err));
        expectExportRefused(thermal, "px4", dir.filePath("tc.params"),
                            "its thermal section was fitted to readings the board's stored "
                            "calibration had already corrected");
        if (QTest::currentTestFailed()) return;
        // A board's own thermal curves, then the gyro fitted to the log on top: the kept curve
        // is moved to the residual bias, so it is a residual too.
        const QString raw_soak = dir.filePath("soak.csv"), moved = dir.filePath("moved.json");
        QCOMPARE(
            cli({"simulate", "--scenario", "thermal-soak", "--seed", "9", "-o", raw_soak}).code, 0);
        r = cli({"calibrate", "thermal", raw_soak, "-o", moved});
        QVERIFY2(r.code == 0 && !r.err.contains("logged corrected"), qPrintable(r.err));
        // The log's first two minutes: a 40-minute still recording takes the gyro's noise fit
        // over a minute.
        imuwb::Session start = imuwb::sim::simulate(soak).session;
        start.samples.resize(12000);
        start.truth.resize(12000);
        const imuwb::test::Bytes start_bytes =
            imuwb::test::arduPilotLog(start, {{"INS_GYROFFS_Z", -0.004}});
        const QString start_log = dir.filePath("00000047.BIN");
        QVERIFY(writeBytes(start_log, start_bytes, start_bytes.size()));
        r = cli({"calibrate", "gyro", start_log, "--calibration", moved, "-o", moved});
        QVERIFY2(r.code == 0 && r.err.contains("the kept thermal gyro curve was moved"),
                 qPrintable(r.err));
        QFile moved_file(moved);
        QVERIFY(moved_file.open(QIODevice::ReadOnly));
        const QJsonObject residuals = QJsonDocument::fromJson(moved_file.readAll())
                                          .object()["quality"]
                                          .toObject()["fitted_on_corrected_log"]
                                          .toObject();
        QVERIFY2(residuals.contains("thermal") && residuals.contains("gyroscope"),
                 qPrintable(QJsonDocument(residuals).toJson()));
        // Nor does the board registry take a residual as the board's calibration.
        const QString registry = "sqlite:" + dir.filePath("boards.sqlite");
        r = cli({"boards", "add", from_csv, "--board", "B1", "--registry", registry});
        QCOMPARE(r.code, 1);
        QVERIFY2(r.err.contains(
                     "was fitted to readings the board's stored calibration had already corrected"),
                 qPrintable(r.err));
        r = cli({"boards", "list", "--registry", registry});
        QVERIFY2(!r.out.contains("B1"), qPrintable(r.out));
    }

    // Measured: the Cube Orange log cut at 400 000 bytes (a log whose writer lost power: the
    // brownouts of ../shared/datasets/px4-flights) converted to 2.6 s of its 6.5 s with exit 0
    // and not a word; only `info` and a `# damage:` line in the CSV said so. Reading what is
    // there is right; keeping quiet about what is not is not.
    void aDamagedFlightLogIsReadAndSaidToBe() {
        QFile whole(QString(IMUWB_SHARED_DIR) + "/datasets/px4-ulog/sample_log_small.ulg");
        QVERIFY(whole.open(QIODevice::ReadOnly));
        QTemporaryDir dir;
        const QString cut = dir.filePath("cut.ulg");
        QFile part(cut);
        QVERIFY(part.open(QIODevice::WriteOnly));
        part.write(whole.read(400000));
        part.close();
        for (const QStringList& args :
             {QStringList{"convert", cut, "-o", dir.filePath("cut.csv")},
              QStringList{"evaluate", cut, "--filter", "robust"},
              QStringList{"estimate", cut, "-o", dir.filePath("cut-est.csv")}}) {
            const Run r = cli(args);
            QVERIFY2(r.code == 0, qPrintable(args.join(' ') + ": " + r.err));
            QVERIFY2(r.err.contains(cut + ": damaged") && r.err.contains("byte 399"),
                     qPrintable(args.join(' ') + ": " + r.err));
        }
        // An intact log says nothing of the kind.
        const Run intact = cli({"convert", whole.fileName(), "-o", dir.filePath("whole.csv")});
        QCOMPARE(intact.code, 0);
        QVERIFY2(!intact.err.contains("damaged"), qPrintable(intact.err));
    }

    // Scored against an autopilot's own estimate, the gyro alone is the yardstick: the report
    // shows it beside the filters, so a reader sees whether aiding helped or hurt.
    void evaluateAgainstAnAutopilotShowsTheGyroAlone() {
        const QString log = QString(IMUWB_SHARED_DIR) + "/datasets/px4-flights/ekf_failure.ulg";
        Run r = cli({"evaluate", log, "--filter", "paper", "--to", "60", "--json"});
        QCOMPARE(r.code, 0);
        const QList<QJsonObject> lines = jsonLines(r.out);
        QCOMPARE(lines.size(), 2);
        const QJsonObject& paper = lines[0];
        const QJsonObject& gyro = lines[1];
        QCOMPARE(paper["filter"].toString(), QString("paper"));
        QCOMPARE(gyro["filter"].toString(), QString("gyro"));
        QCOMPARE(gyro["reference"].toString(), QString("reference"));
        QVERIFY(paper["scored_to_s"].toDouble() <= 60.0 && paper["scored_to_s"].toDouble() > 59.9);
        // 0-60 s of a 79.5 s log at 199 Hz.
        QVERIFY(paper["scored"].toInt() > 11000 && paper["scored"].toInt() < 12100);
        r = cli({"evaluate", log, "--filter", "paper", "--set", "acc_noise=0.2"});
        QCOMPARE(r.code, 0);
        QVERIFY2(r.out.contains("\ngyro "), qPrintable(r.out));
    }

    // Measured: `--align-reference auto` on a BROAD trial refused ("no reference attitude to
    // align"): only a second device's reference could be aligned, not a truth recorded on
    // another clock (an optical system's). Now the scored attitudes are aligned, whichever they
    // are, and the offset is in the JSON.
    void evaluateAlignsATruthFromAnotherClock() {
        const QString trial =
            QString(IMUWB_SHARED_DIR) + "/datasets/broad/06_undisturbed_fast_rotation_A.mat";
        Run r = cli({"evaluate", trial, "--align-reference", "auto", "--json"});
        QCOMPARE(r.code, 0);
        const QJsonObject aligned = QJsonDocument::fromJson(r.out.toUtf8()).object();
        QCOMPARE(aligned["reference"].toString(), QString("truth"));
        const double offset = aligned["reference_offset_s"].toDouble();
        QVERIFY2(offset < -0.0015 && offset > -0.0035, qPrintable(QString::number(offset)));
        r = cli({"evaluate", trial, "--json"});
        QCOMPARE(r.code, 0);
        const QJsonObject recorded = QJsonDocument::fromJson(r.out.toUtf8()).object();
        QCOMPARE(recorded["reference_offset_s"].toDouble(), 0.0);
        QVERIFY(aligned["inclination_rmse_deg"].toDouble() <
                recorded["inclination_rmse_deg"].toDouble());
        r = cli({"evaluate", trial, "--align-reference", "auto"});
        QVERIFY2(r.out.startsWith("truth offset -0.00"), qPrintable(r.out));
    }

    // The gyro's scale correction robust learned is the user's to see (a gyro that needs
    // `calibrate gyro`): three numbers in the JSON, a line in the text; null for a filter
    // without one.
    void evaluateSaysTheGyrosScale() {
        QString said;
        const QList<QJsonObject> lines =
            evaluateTwoFiltersJson(kBroadTrial21, "robust,paper", said);
        QVERIFY2(lines.size() == 2, qPrintable(said));
        const QJsonArray scale = lines[0]["gyro_scale_correction"].toArray();
        QCOMPARE(scale.size(), 3);
        for (const QJsonValue& axis : scale)  // BROAD's gyro: 0.1-0.3 % slow
            QVERIFY2(std::abs(axis.toDouble()) < 0.01,
                     qPrintable(QString::number(axis.toDouble())));
        QVERIFY(lines[1]["gyro_scale_correction"].isNull());
        const Run r = cli({"evaluate", kBroadTrial21});
        const QRegularExpressionMatch m =
            QRegularExpression("gyro scale +([-+0-9.]+) / ([-+0-9.]+) / ([-+0-9.]+) %")
                .match(r.out);
        QVERIFY2(m.hasMatch(), qPrintable(r.out));
        for (int axis = 0; axis < 3; ++axis)
            QCOMPARE(m.captured(axis + 1),
                     QString::asprintf("%+.2f", 1e2 * scale[axis].toDouble()));
    }

    // The magnetometer's delay the filter found is the user's to see (to set it in firmware, or
    // in PX4's EKF2_MAG_DELAY): in the JSON and the text; null for a filter without one.
    void evaluateSaysTheMagnetometersDelay() {
        QString said;
        const QList<QJsonObject> lines = evaluateTwoFiltersJson(kBroadTrial21, "robust,gyro", said);
        QVERIFY2(lines.size() == 2, qPrintable(said));
        const QJsonObject& robust = lines[0];
        const QJsonObject& gyro = lines[1];
        const double delay = robust["mag_delay_s"].toDouble();
        QVERIFY2(delay > 0.009 && delay < 0.014, qPrintable(QString::number(delay)));
        QVERIFY(robust["rejections"].toObject()["held_mag"].toInt() > 1000);
        QVERIFY(gyro["mag_delay_s"].isNull());
        // The text says the same number as the JSON.
        const Run r = cli({"evaluate", kBroadTrial21});
        const QRegularExpressionMatch m =
            QRegularExpression("magnetometer delay +([0-9.]+) ms behind the gyro").match(r.out);
        QVERIFY2(m.hasMatch(), qPrintable(r.out));
        QCOMPARE(m.captured(1), QString::number(1e3 * delay, 'f', 2));
    }

    void evaluateRefusesWhenNothingIsScored() {
        const QString log = QString(IMUWB_SHARED_DIR) + "/datasets/px4-flights/ekf_failure.ulg";
        Run r = cli({"evaluate", log, "--from", "100", "--json"});
        QCOMPARE(r.code, 1);
        QVERIFY(r.out.isEmpty());
        QVERIFY2(r.err.contains("nothing to score") && r.err.contains("100"), qPrintable(r.err));
        r = cli({"evaluate", log, "--from", "30", "--to", "20"});
        QCOMPARE(r.code, 2);
        QVERIFY2(r.err.contains("--to"), qPrintable(r.err));
        r = cli({"evaluate", log, "--from", "-1"});
        QCOMPARE(r.code, 2);
        // Measured: a session whose truth is empty on every row was refused "between -inf and
        // inf s"; the part says only the bounds the user gave.
        QTemporaryDir dir;
        const QString session = dir.filePath("s.csv"), blank = dir.filePath("blank.csv");
        QCOMPARE(cli({"simulate", "--scenario", "static", "--duration", "3", "-o", session}).code,
                 0);
        QFile in(session), out(blank);
        QVERIFY(in.open(QIODevice::ReadOnly) && out.open(QIODevice::WriteOnly));
        for (QByteArray line : in.readAll().split('\n')) {
            QList<QByteArray> cells = line.split(',');
            if (!line.isEmpty() && std::isdigit(static_cast<unsigned char>(line[0])))
                for (int c = 10; c < 14; ++c) cells[c].clear();  // true_qw .. true_qz
            out.write(cells.join(',') + '\n');
        }
        out.close();
        for (const auto& [bounds, words] : QList<QPair<QStringList, QString>>{
                 {{}, "none of the 301 samples has a reference attitude"},
                 {{"--from", "1"}, "none of the 201 samples from 1 s on has a reference attitude"},
                 {{"--to", "1"}, "none of the 101 samples up to 1 s has a reference attitude"},
                 {{"--from", "1", "--to", "2"},
                  "none of the 101 samples between 1 and 2 s has a reference attitude"}}) {
            r = cli(QStringList{"evaluate", blank} + bounds);
            QCOMPARE(r.code, 1);
            QVERIFY2(r.err.contains(words) && !r.err.contains("inf"), qPrintable(r.err));
        }
        // A review's case: a session naming a reference device without an alignment verdict
        // (metadata a user can write) crashed evaluate (exit 139); it is scored as any other.
        QFile plain(session), named(dir.filePath("named.csv"));
        QVERIFY(plain.open(QIODevice::ReadOnly) && named.open(QIODevice::WriteOnly));
        named.write("# reference_device: x\n" + plain.readAll());
        named.close();
        r = cli({"evaluate", named.fileName()});
        QVERIFY2(r.code == 0, qPrintable(QString::number(r.code) + ": " + r.err));
    }

    // Without a magnetometer the filters run in 6D and the heading is scored relative to the
    // reference's at the start (a 6D filter has no absolute heading).
    void sessionWithoutMagnetometerRunsInSixD() {
        QTemporaryDir dir;
        const QString session = dir.filePath("static.csv");
        QCOMPARE(cli({"simulate", "--scenario", "static", "--duration", "30", "-o", session}).code,
                 0);
        QFile in(session);
        QVERIFY(in.open(QIODevice::ReadOnly));
        QByteArray zeroed;
        while (!in.atEnd()) {
            QByteArray line = in.readLine();
            if (!line.startsWith('#') && !line.startsWith("t_s")) {
                QList<QByteArray> cells = line.split(',');
                for (int c = 7; c < 10; ++c) cells[c] = "0";
                line = cells.join(',');
            }
            zeroed += line;
        }
        in.close();
        const QString nomag = dir.filePath("nomag.csv");
        QFile out(nomag);
        QVERIFY(out.open(QIODevice::WriteOnly));
        out.write(zeroed);
        out.close();
        Run r = cli({"evaluate", nomag, "--filter", "robust", "--json"});
        QCOMPARE(r.code, 0);
        QVERIFY2(r.err.contains("no usable magnetometer"), qPrintable(r.err));
        const QJsonObject j = QJsonDocument::fromJson(r.out.toUtf8()).object();
        QCOMPARE(j["magnetometer"].toString(), QString("absent"));
        // The board sits at 30 deg of yaw; scored from its start the heading only drifts.
        QVERIFY2(j["heading_rmse_deg"].toDouble() < 1.0, qPrintable(r.out));
        r = cli({"evaluate", session, "--filter", "robust", "--json"});
        QCOMPARE(QJsonDocument::fromJson(r.out.toUtf8()).object()["magnetometer"].toString(),
                 QString("present"));
    }

    void wrongUsageExitsTwo() {
        QCOMPARE(cli({"simulate", "--scenario", "static"}).code, 2);  // no -o
        QCOMPARE(cli({"evaluate", "x.csv", "--filter", "kalman"}).code, 2);
        QCOMPARE(cli({"frobnicate"}).code, 2);
        // A new user's walk: an unknown scenario exited 1, as if the simulation had failed.
        const Run scenario = cli({"simulate", "--scenario", "nope", "-o", "nope.csv"});
        QCOMPARE(scenario.code, 2);
        QVERIFY2(scenario.err.contains("--scenario nope is not one of static, "),
                 qPrintable(scenario.err));
        // ... and --help lists them (it did not).
        const Run help = cli({"simulate", "--help"});
        QVERIFY2(help.code == 0 && help.out.contains("scenarios: static, static-long, tumble"),
                 qPrintable(help.out));
        const Run r = cli({"simulate", "--bogus"});
        QCOMPARE(r.code, 2);
        QVERIFY(r.err.contains("unknown option --bogus"));
        QTemporaryDir dir;
        const QString soak = dir.filePath("soak.csv");
        const Run t =
            cli({"simulate", "--scenario", "static", "--temperature", "5x:55", "-o", soak});
        QCOMPARE(t.code, 2);
        QVERIFY2(t.err.contains("-40..125"), qPrintable(t.err));
        QVERIFY(!QFile::exists(soak));
        const Run hot =
            cli({"simulate", "--scenario", "static", "--temperature", "5:200", "-o", soak});
        QVERIFY(hot.code != 0);
        QVERIFY2(hot.err.contains("-40..125"), qPrintable(hot.err));
        QVERIFY(!QFile::exists(soak));
    }

    // A new user's walk: another tool's CSV (an Arduino sketch's log, `time_ms,ax_g,...`) could
    // not be read at all (--columns was on `record` only), and the refusal did not say which
    // columns a session file has. `convert --columns auto|MAPPING` reads it through the ascii
    // decoder's header names or mapping.
    void anotherToolsCsvIsConvertedByItsColumns() {
        QTemporaryDir dir;
        const auto write = [&](const char* name, const QByteArray& text) {
            QFile f(dir.filePath(name));
            if (!f.open(QIODevice::WriteOnly)) return QString();
            f.write(text);
            return f.fileName();
        };
        QByteArray logged = "time_ms,ax_g,ay_g,az_g,gx_dps,gy_dps,gz_dps,mx_uT,my_uT,mz_uT\n";
        QByteArray bare;
        for (int i = 0; i < 200; ++i) {
            const QByteArray row = "0.01,-0.02,-1.0,0.5,-0.25,0.125,20.0,5.0,40.0\n";
            logged += QByteArray::number(10 * i) + "," + row;
            bare += row;
        }
        bare.chop(1);  // a last line without its end counts (a review: it was lost)
        const QString arduino = write("arduino.csv", logged), plain = write("plain.txt", bare);

        const Run refused = cli({"evaluate", arduino});
        QVERIFY2(refused.code == 1 && refused.err.contains("unknown column 'time_ms'") &&
                     refused.err.contains("t_s, acc_x_mps2") && refused.err.contains("convert") &&
                     refused.err.contains("--columns"),
                 qPrintable(refused.err));

        const QString session = dir.filePath("session.csv");
        const Run converted = cli({"convert", arduino, "--columns", "auto", "-o", session});
        QVERIFY2(converted.code == 0 && converted.out.contains("200 samples"),
                 qPrintable(converted.err + converted.out));
        // The session's data rows and the time of the last one.
        const auto rows = [](const QString& path) {
            QFile f(path);
            QList<QByteArray> data;
            if (f.open(QIODevice::ReadOnly))
                for (const QByteArray& line : f.readAll().split('\n'))
                    if (!line.isEmpty() && line[0] != '#' && !line.startsWith("t_s"))
                        data.push_back(line);
            return data;
        };
        const QList<QByteArray> converted_rows = rows(session);
        QCOMPARE(converted_rows.size(), 200);
        QCOMPARE(converted_rows.last().split(',').first().toDouble(), 1.99);
        QFile written(session);
        QVERIFY(written.open(QIODevice::ReadOnly));
        const QByteArray csv = written.readAll();
        // 1 g is 9.80665 m/s^2, 0.5 deg/s 0.0087 rad/s, the time in seconds.
        QVERIFY2(csv.contains("\n0.01,0.0980665,-0.196133,-9.80665,0.008726646259971648,"),
                 csv.left(800).constData());

        // No time column: the rate is needed, and then it is the clock.
        const QString mapping = "acc=0,1,2@g;gyro=3,4,5@deg/s;mag=6,7,8@uT";
        const Run no_rate = cli({"convert", plain, "--columns", mapping, "-o", session + "2"});
        QVERIFY2(no_rate.code == 1 && no_rate.err.contains("--rate"), qPrintable(no_rate.err));
        QVERIFY(!QFile::exists(session + "2"));
        const Run rated =
            cli({"convert", plain, "--columns", mapping, "--rate", "50", "-o", session + "2"});
        QVERIFY2(
            rated.code == 0 && rated.out.contains("200 samples") && !rated.out.contains("early"),
            qPrintable(rated.err));
        // A line not read in a clockless log shifts the later times, which is said.
        const QString cut = write("cut.txt", "1,2,3\n" + bare);
        const Run shifted =
            cli({"convert", cut, "--columns", mapping, "--rate", "50", "-o", session + "c"});
        QVERIFY2(shifted.code == 0 && shifted.out.contains("1 lines not read") &&
                     shifted.out.contains("one period (1 / --rate) early"),
                 qPrintable(shifted.out));
        QCOMPARE(rows(session + "2").last().split(',').first().toDouble(), 3.98);
        // A logger's wide lines (60 columns, longer than a port's 512-character limit) are read.
        QByteArray wide;
        for (int i = 0; i < 100; ++i) {
            wide += "0.01,-0.02,-1.0,0.5,-0.25,0.125,20.0,5.0,40.0";
            for (int extra = 0; extra < 51; ++extra) wide += ",123456.789012";
            wide += "\n";
        }
        const QString wide_log = write("wide.txt", wide);
        QVERIFY(wide.indexOf('\n') > 600);
        const QString wide_mapping = "acc=0,1,2@g;gyro=3,4,5@deg/s;mag=6,7,8@uT";
        const Run wide_ok = cli(
            {"convert", wide_log, "--columns", wide_mapping, "--rate", "10", "-o", session + "w"});
        QVERIFY2(wide_ok.code == 0 && wide_ok.out.contains("100 samples"),
                 qPrintable(wide_ok.err + wide_ok.out));
        // A rate beside a time column is a contradiction; a wrong mapping names its part.
        QCOMPARE(cli({"convert", arduino, "--columns", "auto", "--rate", "50", "-o", session + "3"})
                     .code,
                 2);
        const Run bad = cli({"convert", plain, "--columns", "acc=0,1@g", "-o", session + "3"});
        QVERIFY2(bad.code == 2 && bad.err.contains("acc"), qPrintable(bad.err));
        // A file of which nothing reads as samples is refused, not written empty.
        const QString words = write("words.txt", "hello world\nthis is not a log\n");
        const Run nothing = cli({"convert", words, "--columns", "auto", "-o", session + "3"});
        QVERIFY2(nothing.code == 1 && nothing.err.contains("no line"), qPrintable(nothing.err));
        QVERIFY(!QFile::exists(session + "3"));
    }

    void badInputExitsOneWithWhereAndWhat() {
        QTemporaryDir dir;
        QFile f(dir.filePath("bad.csv"));
        QVERIFY(f.open(QIODevice::WriteOnly));
        f.write(
            "t_s,acc_x_mps2,acc_y_mps2,acc_z_mps2,gyro_x_radps,gyro_y_radps,gyro_z_radps,"
            "mag_x_uT,mag_y_uT,mag_z_uT\n0,0,0,x,0,0,0,1,1,1\n");
        f.close();
        const Run r = cli({"evaluate", f.fileName()});
        QCOMPARE(r.code, 1);
        QVERIFY2(r.err.contains("bad.csv:2:7:"), qPrintable(r.err));
        QCOMPARE(cli({"evaluate", dir.filePath("none.csv")}).code, 1);
    }

    void benchPrintsOneObjectPerFilter() {
        const Run r = cli({"bench", "--seconds", "5", "--repeats", "1", "--json"});
        QCOMPARE(r.code, 0);
        const QStringList lines = r.out.trimmed().split('\n');
        QCOMPARE(lines.size(), 4);
        for (const QString& line : lines) {
            const QJsonObject j = QJsonDocument::fromJson(line.toUtf8()).object();
            QVERIFY(j.contains("filter"));
            QVERIFY(j["samples_per_second"].toDouble() > 1000.0);
        }
    }

    void benchTakesAConfiguration() {
        const Run r = cli({"bench", "--filter", "paper", "--set", "estimate_mag_delay=0",
                           "--seconds", "2", "--repeats", "1", "--json"});
        QCOMPARE(r.code, 0);
        const QJsonObject j = QJsonDocument::fromJson(r.out.trimmed().toUtf8()).object();
        QCOMPARE(j["set"].toString(), QString("estimate_mag_delay=0"));
        const Run bad = cli({"bench", "--filter", "paper", "--set", "acc_noise=-1", "--seconds",
                             "2", "--repeats", "1"});
        QCOMPARE(bad.code, 2);
        QVERIFY2(bad.err.contains("acc_noise"), qPrintable(bad.err));
        QVERIFY(bad.out.isEmpty());
        QCOMPARE(cli({"bench", "--filter", "gyro", "--set", "acc_noise=1"}).code, 2);
    }
};

QTEST_GUILESS_MAIN(TestCli)
#include "test_cli.moc"
