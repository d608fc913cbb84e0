// SPDX-License-Identifier: GPL-3.0-or-later
// The device link end to end on real pseudo-terminals: the simulated board (`board`) streams,
// `record` reads through QSerialPort, and the recordings are read back and replayed.
#include <sys/resource.h>
#include <QFile>
#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <QProcess>
#include <QRegularExpression>
#include <QTemporaryDir>
#include <QtTest>

#include <csignal>

#include "imuwb/device/recorder.h"
#include "imuwb/device/replay_session.h"
#include "imuwb/evaluation.h"
#include "imuwb/filter_factory.h"
#include "imuwb/io/session_csv.h"
#include "imuwb/io/session_loader.h"
#include "imuwb/io/session_manifest.h"
#include "imuwb/orientation_error.h"
#include "imuwb/sim/simulator.h"

using namespace imuwb;

namespace {

// A board process and the path of its pty.
struct Board {
    QProcess process;
    QString path;
};

std::unique_ptr<Board> startBoard(const QStringList& args) {
    auto b = std::make_unique<Board>();
    b->process.start(IMUWB_CLI, QStringList{"board"} + args);
    if (!b->process.waitForReadyRead(10000)) qFatal("the board printed no path");
    b->path = QString::fromUtf8(b->process.readLine()).trimmed();
    return b;
}

// The simulated board with a simulated Xsens mounted beside it (align-wiggle at 4x, ideal
// sensors; the reference at 100 Hz, its clock 0.25 s ahead and 50 ppm fast, mounted at rpy 3,
// -2, 10 deg, its earth frame 5 deg off in heading), and its two ptys (empty when not named).
struct BoardWithReference {
    QProcess process;
    QString board_pty, reference_pty;
};

std::unique_ptr<BoardWithReference> startBoardWithReference() {
    auto b = std::make_unique<BoardWithReference>();
    b->process.start(IMUWB_CLI, {"board",
                                 "--protocol",
                                 "native",
                                 "--rate",
                                 "200",
                                 "--scenario",
                                 "align-wiggle",
                                 "--sensor",
                                 "ideal",
                                 "--speed",
                                 "4",
                                 "--wait-for-reader",
                                 "--reference-device",
                                 "xsens",
                                 "--reference-rate",
                                 "100",
                                 "--reference-offset",
                                 "0.25",
                                 "--reference-drift-ppm",
                                 "50",
                                 "--reference-mounting",
                                 "rpy:3,-2,10",
                                 "--reference-heading-deg",
                                 "5"});
    QStringList lines;
    while (lines.size() < 2 && b->process.waitForReadyRead(10000))
        while (lines.size() < 2 && b->process.canReadLine())
            lines << QString::fromUtf8(b->process.readLine()).trimmed();
    if (lines.size() == 2) {
        b->board_pty = lines[0];
        b->reference_pty = lines[1];
    }
    return b;
}

QJsonObject record(const QString& port, const QString& name, double seconds,
                   const QStringList& extra = {}, QString* err = nullptr) {
    QProcess p;
    p.start(IMUWB_CLI, QStringList{"record", "--port", port, "--seconds", QString::number(seconds),
                                   "-o", name, "--json"} +
                           extra);
    p.waitForFinished(static_cast<int>(seconds * 1000) + 20000);
    if (err) *err = QString::fromUtf8(p.readAllStandardError());
    if (p.exitCode() != 0) qWarning("record failed: %s", p.readAllStandardError().constData());
    return QJsonDocument::fromJson(p.readAllStandardOutput()).object();
}

// Every decoded sample must be one of the simulated ones (float32 on the wire), in order.
int matchesSimulation(const Session& recorded, const std::string& scenario, double rate,
                      double acc_tol) {
    sim::SimulationSpec spec;
    spec.scenario = scenario;
    spec.rate_hz = rate;
    const auto sim = sim::simulate(spec);
    std::size_t next = 0, mismatches = 0;
    for (const ImuSample& s : recorded.samples) {
        bool found = false;
        for (std::size_t k = 0; k < 200 && !found; ++k) {
            const std::size_t j = (next + k) % sim.session.samples.size();
            const ImuSample& t = sim.session.samples[j];
            if ((s.acc_mps2 - t.acc_mps2).cwiseAbs().maxCoeff() < acc_tol &&
                (s.mag_uT - t.mag_uT).cwiseAbs().maxCoeff() < 1e-3) {
                found = true;
                next = j + 1;
            }
        }
        mismatches += !found;
    }
    return static_cast<int>(mismatches);
}

}  // namespace

class TestDeviceLink : public QObject {
    Q_OBJECT
  private slots:
    // The target at a test's length: 1 kHz native frames through a pty, nothing lost
    // or corrupted, and the replay of the raw bytes gives the same session.
    void nativeAt1kHzLosesNothing() {
        QTemporaryDir dir;
        auto board = startBoard({"--protocol", "native", "--rate", "1000", "--duration", "6"});
        const QString name = dir.filePath("rec");
        const QJsonObject r = record(board->path, name, 3.0);
        QCOMPARE(r["protocol"].toString(), QString("native"));
        QVERIFY2(r["samples"].toInt() > 2500, qPrintable(QString::number(r["samples"].toInt())));
        QCOMPARE(r["lost"].toInt(), 0);
        QCOMPARE(r["rejected_frames"].toInt(), 0);
        const Session s = io::readSessionCsv((name + ".csv").toStdString());
        QCOMPARE(static_cast<int>(s.samples.size()), r["samples"].toInt());
        QCOMPARE(matchesSimulation(s, "tumble", 1000.0, 1e-5), 0);
        for (std::size_t i = 1; i < s.samples.size(); ++i)
            QVERIFY(std::abs(s.samples[i].t_s - s.samples[i - 1].t_s - 1e-3) < 1e-6);
        QVERIFY(!s.reference.empty() && !isMissing(s.reference[10]));
        // Replay through the same pipeline.
        QProcess replay;
        replay.start(IMUWB_CLI, {"replay", name, "-o", dir.filePath("replay.csv"), "--json"});
        QVERIFY(replay.waitForFinished(30000));
        QCOMPARE(replay.exitCode(), 0);
        const Session again = io::readSessionCsv(dir.filePath("replay.csv").toStdString());
        QCOMPARE(again.samples.size(), s.samples.size());
        QCOMPARE(again.samples.back().acc_mps2, s.samples.back().acc_mps2);
        // The recording's own CSV is part of it (its metadata, its temperature column): a replay
        // does not write over it (it did, silently, when -o named it).
        const QByteArray own = [&] {
            QFile f(name + ".csv");
            return f.open(QIODevice::ReadOnly) ? f.readAll() : QByteArray();
        }();
        QProcess over;
        over.start(IMUWB_CLI, {"replay", name, "-o", name + ".csv"});
        QVERIFY(over.waitForFinished(30000));
        QVERIFY(over.exitCode() != 0);
        const QString why = QString::fromUtf8(over.readAllStandardError());
        QVERIFY2(why.contains("the recording's own"), qPrintable(why));
        QFile kept(name + ".csv");
        QVERIFY(kept.open(QIODevice::ReadOnly));
        QCOMPARE(kept.readAll(), own);
        board->process.kill();
        board->process.waitForFinished();
    }

    // One byte in a hundred flipped: no corrupted sample accepted, at least 95 % of the frames
    // the board sent intact decoded (the board waits for the reader, so it sends nothing the
    // recording does not see).
    void corruptedBytesAreRejectedNotAccepted() {
        for (const QString protocol : {"native", "mavlink"}) {
            QTemporaryDir dir;
            auto board = startBoard({"--protocol", protocol, "--rate", "200", "--corrupt", "0.01",
                                     "--duration", "2", "--wait-for-reader"});
            const QString name = dir.filePath("rec");
            const QJsonObject r = record(board->path, name, 3.5);
            QVERIFY(board->process.waitForFinished(5000));
            const QString report = QString::fromUtf8(board->process.readAllStandardError());
            const QRegularExpressionMatch m =
                QRegularExpression("(\\d+) frames sent intact").match(report);
            QVERIFY2(m.hasMatch(), qPrintable(report));
            const int intact = m.captured(1).toInt();
            QCOMPARE(r["protocol"].toString(), protocol);
            QVERIFY(r["rejected_frames"].toInt() > 0);
            const Session s = io::readSessionCsv((name + ".csv").toStdString());
            QVERIFY2(static_cast<double>(s.samples.size()) >= 0.95 * intact,
                     qPrintable(
                         QString("%1: %2 of %3").arg(protocol).arg(s.samples.size()).arg(intact)));
            QCOMPARE(matchesSimulation(s, "tumble", 200.0, 1e-5), 0);
        }
    }

    void detectsEveryProtocol() {
        for (const QString protocol : {"native", "ascii", "motioncal", "mavlink"}) {
            QTemporaryDir dir;
            auto board = startBoard({"--protocol", protocol, "--rate", "100", "--duration", "4"});
            const QJsonObject r = record(board->path, dir.filePath("rec"), 1.5);
            QCOMPARE(r["protocol"].toString(), protocol);
            QVERIFY2(r["samples"].toInt() > 50, qPrintable(protocol));
            board->process.kill();
            board->process.waitForFinished();
        }
    }

    // Issue 14: signed MAVLink through a real pty. With the board's key every frame verifies;
    // with another key nothing is taken and `record` says why and exits 1.
    void signedMavlinkIsVerifiedWithTheKey() {
        const QString key = "00112233445566778899aabbccddeeff00112233445566778899aabbccddeeff";
        for (const bool right : {true, false}) {
            QTemporaryDir dir;
            auto board = startBoard({"--protocol", "mavlink", "--rate", "200", "--duration", "2",
                                     "--mavlink-key", key, "--wait-for-reader"});
            QString err;
            const QJsonObject r =
                record(board->path, dir.filePath("rec"), 3.0,
                       {"--mavlink-key", right ? key : QString(64, QChar('e'))}, &err);
            if (right) {
                QVERIFY2(r["samples"].toInt() >= 350, qPrintable(err));
                QVERIFY(r["signatures_verified"].toInt() >= r["samples"].toInt());
                QCOMPARE(r["signatures_refused"].toInt(), 0);
                QCOMPARE(r["signatures_unverified"].toInt(), 0);
            } else {
                QCOMPARE(r["samples"].toInt(), 0);
                QVERIFY(r["signatures_refused"].toInt() >= 350);
                QVERIFY2(err.contains("not signed with the key"), qPrintable(err));
            }
            board->process.kill();
            board->process.waitForFinished();
        }
    }

    // Crash safety: a recorder killed with SIGKILL leaves files that read, missing at most the
    // last 100 ms.
    void recordingSurvivesKillDashNine() {
        QTemporaryDir dir;
        auto board = startBoard({"--protocol", "native", "--rate", "1000", "--duration", "8"});
        const QString name = dir.filePath("killed");
        QProcess rec;
        rec.start(IMUWB_CLI, {"record", "--port", board->path, "-o", name});
        QVERIFY(rec.waitForStarted());
        QTest::qWait(2000);
        QVERIFY(QFileInfo(name + ".csv").size() > 0);
        const qint64 size_before_kill = QFileInfo(name + ".csv").size();
        ::kill(static_cast<pid_t>(rec.processId()), SIGKILL);
        QVERIFY(rec.waitForFinished(5000));
        QCOMPARE(rec.exitStatus(), QProcess::CrashExit);
        const Session s = io::readSessionCsv((name + ".csv").toStdString());
        QVERIFY2(s.samples.size() > 1000, qPrintable(QString::number(s.samples.size())));
        QVERIFY(QFileInfo(name + ".csv").size() >= size_before_kill);
        const device::RawRecording raw = device::readRawRecording((name + ".raw").toStdString());
        QCOMPARE(raw.truncated_tail_bytes, std::size_t{0});
        QVERIFY(!raw.records.empty());
        board->process.kill();
        board->process.waitForFinished();
    }

    // Measured (a new user's walk): `record` on a board that had been writing with no reader
    // took the port's backlog for its first read. A 100 Hz MotionCal board gave 508 samples in
    // 2.1 s, the first 50 of them 1 us apart; with a board clock a 15.6 s recording spanned
    // 39.6 s, and a reference beside it could not be aligned. What waited in the port before it
    // opened is of no known time: it is not taken.
    void whatWaitedInThePortBeforeItOpenedIsNotTaken() {
        auto board = startBoard({"--protocol", "motioncal", "--rate", "100", "--duration", "30"});
        QTest::qWait(3000);  // the board writes on into the pty: a backlog of ~300 lines
        QTemporaryDir dir;
        const QString name = dir.filePath("late");
        QProcess rec;
        rec.start(IMUWB_CLI, {"record", "--port", board->path, "--seconds", "2", "-o", name});
        QVERIFY(rec.waitForFinished(30000));
        QCOMPARE(rec.exitCode(), 0);
        const Session s = io::readSessionCsv((name + ".csv").toStdString());
        board->process.kill();
        board->process.waitForFinished();
        // About 2 s at 100 Hz (the recording's own seconds), not the backlog as well.
        QVERIFY2(s.samples.size() > 150 && s.samples.size() < 260,
                 qPrintable(QString::number(s.samples.size())));
        int short_steps = 0;
        for (std::size_t i = 1; i < s.samples.size(); ++i)
            short_steps += s.samples[i].t_s - s.samples[i - 1].t_s < 1e-3;
        QVERIFY2(short_steps < 10, qPrintable(QString::number(short_steps)));
    }

    // Measured: a recording the user stopped with Ctrl-C (or that reached --seconds) ended
    // with "disconnected: /dev/pts/N: closed", as if the board had gone; it says only what it
    // wrote.
    void aRecordingItsUserStoppedDoesNotSayDisconnected() {
        auto board = startBoard({"--protocol", "motioncal", "--rate", "100", "--duration", "30"});
        QTemporaryDir dir;
        for (const bool interrupted : {true, false}) {
            const QString name = dir.filePath(interrupted ? "interrupted" : "timed");
            QProcess rec;
            rec.start(IMUWB_CLI, QStringList{"record", "--port", board->path, "-o", name} +
                                     (interrupted ? QStringList{} : QStringList{"--seconds", "1"}));
            QVERIFY(rec.waitForStarted());
            if (interrupted) {
                QTest::qWait(2000);
                ::kill(static_cast<pid_t>(rec.processId()), SIGINT);
            }
            QVERIFY(rec.waitForFinished(30000));
            QCOMPARE(rec.exitCode(), 0);
            const QString err = QString::fromUtf8(rec.readAllStandardError());
            QVERIFY2(err.contains("connected to " + board->path), qPrintable(err));
            QVERIFY2(!err.contains("disconnected"), qPrintable(err));
            QVERIFY(io::readSessionCsv((name + ".csv").toStdString()).samples.size() > 50);
        }
        board->process.kill();
        board->process.waitForFinished();
    }

    // MotionCal's packet to a MotionCal-compatible board, and its Cal1:/Cal2: echo checked; a
    // board that does not echo is reported, not taken as verified.
    void calibrationSentToTheBoardIsVerifiedByItsEcho() {
        QTemporaryDir dir;
        const QString session = dir.filePath("tumble.csv"), profile = dir.filePath("mag.json");
        QProcess sim;
        sim.start(IMUWB_CLI,
                  {"simulate", "--scenario", "tumble", "--sensor", "raw", "-o", session});
        QVERIFY(sim.waitForFinished(60000));
        QProcess cal;
        cal.start(IMUWB_CLI, {"calibrate", "mag", session, "-o", profile});
        QVERIFY(cal.waitForFinished(60000));
        QCOMPARE(cal.exitCode(), 0);
        // Measured (an emulated Arduino): the packet was sent once, as the port opened, into a
        // board that a DTR reset had sent to its bootloader for 1.5 s: "no echo" every time; and
        // the stored calibration PJRC's sketch prints every so often was taken for the answer
        // (a false mismatch). The packet is sent again each second until the echo matches; a
        // board that never takes it has the old calibration it prints as the verdict.
        const struct {
            QStringList board, send;
            int code;
            const char* said;
        } cases[] = {
            {{"--protocol", "motioncal"}, {"--timeout", "2"}, 0, "verified"},
            {{"--protocol", "native"}, {"--timeout", "2"}, 1, "no Cal1:/Cal2: echo"},
            {{"--protocol", "motioncal", "--boot-s", "1.5", "--print-calibration-every", "0.3"},
             {"--timeout", "5", "--no-dtr"},
             0,
             "verified"},
            {{"--protocol", "motioncal", "--boot-s", "60", "--print-calibration-every", "0.3"},
             {"--timeout", "2"},
             1,
             "the echo does not match"},
        };
        for (const auto& c : cases) {
            auto board = startBoard(c.board + QStringList{"--rate", "100", "--duration", "10"});
            QProcess send;
            send.start(IMUWB_CLI,
                       QStringList{"send-calibration", "--port", board->path, profile} + c.send);
            QVERIFY(send.waitForFinished(20000));
            const QString out = QString::fromUtf8(send.readAllStandardOutput());
            QCOMPARE(send.exitCode(), c.code);
            QVERIFY2(out.contains(c.said), qPrintable(c.board.join(' ') + ": " + out));
            // A new user's walk: a mismatch said "soft iron differs (... this one may not
            // [echo])": neither the numbers nor that the board did echo.
            if (QString(c.said).contains("does not match"))
                QVERIFY2(
                    out.contains(" sent ") && out.contains(", echoed ") && !out.contains("may not"),
                    qPrintable(out));
            board->process.kill();
            board->process.waitForFinished();
        }
        // A port that is not there: said at once, not "no echo from the board" after the
        // whole timeout.
        QElapsedTimer clock;
        clock.start();
        QProcess missing;
        missing.start(IMUWB_CLI,
                      {"send-calibration", "--port", "/dev/ttyNOPE", profile, "--timeout", "5"});
        QVERIFY(missing.waitForFinished(20000));
        const QString missing_err = QString::fromUtf8(missing.readAllStandardError());
        QCOMPARE(missing.exitCode(), 1);
        QVERIFY2(missing_err.contains("/dev/ttyNOPE: no such port; nothing was sent"),
                 qPrintable(missing_err));
        QVERIFY2(clock.elapsed() < 3000, qPrintable(QString::number(clock.elapsed())));
        // A board that goes away and does not come back: the port is named, not the board's
        // echo.
        auto leaving = startBoard({"--protocol", "native", "--rate", "100", "--duration", "1"});
        QProcess gone;
        gone.start(IMUWB_CLI,
                   {"send-calibration", "--port", leaving->path, profile, "--timeout", "3"});
        QVERIFY(gone.waitForFinished(20000));
        const QString gone_out = QString::fromUtf8(gone.readAllStandardOutput());
        QCOMPARE(gone.exitCode(), 1);
        QVERIFY2(gone_out.contains("not verified: the port went away"), qPrintable(gone_out));
        leaving->process.waitForFinished();
    }

    // Unplug and plug back in: a board behind a fixed path (a symlink, like a udev name) goes
    // away and a new one appears; the link reports it, retries and records both.
    void reconnectsWhenTheBoardComesBack() {
        QTemporaryDir dir;
        const QString path = dir.filePath("ttyIMU");
        auto first = startBoard({"--link", path, "--rate", "200", "--disconnect-after", "1.5"});
        QProcess rec;
        rec.start(IMUWB_CLI, {"record", "--port", path, "--seconds", "5", "-o", dir.filePath("rec"),
                              "--json"});
        QVERIFY(first->process.waitForFinished(10000));
        QTest::qWait(500);
        auto second = startBoard({"--link", path, "--rate", "200", "--duration", "10"});
        QVERIFY(rec.waitForFinished(20000));
        const QString err = QString::fromUtf8(rec.readAllStandardError());
        QCOMPARE(err.count("connected to"), 2);
        QVERIFY2(err.contains("disconnected"), qPrintable(err));
        // Measured before: "Inappropriate ioctl for device", the errno of QSerialPort's ioctl.
        QVERIFY2(err.contains("the device went away"), qPrintable(err));
        QVERIFY2(!err.contains("Inappropriate ioctl"), qPrintable(err));
        const QJsonObject r = QJsonDocument::fromJson(rec.readAllStandardOutput()).object();
        QVERIFY2(r["samples"].toInt() > 500, qPrintable(QString::number(r["samples"].toInt())));
        const Session s = io::readSessionCsv(dir.filePath("rec.csv").toStdString());
        QCOMPARE(static_cast<int>(s.samples.size()), r["samples"].toInt());
        // The outage is a gap of its own length in the timeline (measured before: it vanished,
        // every step stayed 0.005 s), and the statistics count it.
        double widest_step = 0.0;
        for (std::size_t i = 1; i < s.samples.size(); ++i) {
            QVERIFY(s.samples[i].t_s > s.samples[i - 1].t_s);
            widest_step = std::max(widest_step, s.samples[i].t_s - s.samples[i - 1].t_s);
        }
        QCOMPARE(r["outages"].toInt(), 1);
        const double outage = r["outage_seconds"].toDouble();
        QVERIFY2(outage > 0.4, qPrintable(QString::number(outage)));
        QVERIFY2(std::abs(widest_step - outage) < 0.05,
                 qPrintable(QString("gap %1 s, outage %2 s").arg(widest_step).arg(outage)));
        // The host's arrival times are kept beside the board's clock, and show the outage too.
        QCOMPARE(s.host_time_s.size(), s.samples.size());
        double widest_host_step = 0.0;
        for (std::size_t i = 1; i < s.host_time_s.size(); ++i)
            widest_host_step = std::max(widest_host_step, s.host_time_s[i] - s.host_time_s[i - 1]);
        QVERIFY2(
            std::abs(widest_host_step - outage) < 0.05,
            qPrintable(QString("host gap %1 s, outage %2 s").arg(widest_host_step).arg(outage)));
        second->process.kill();
        second->process.waitForFinished();
    }

    // A full disk (here a file size limit, which fails a write the same way): `record` was
    // aborted by its own exception thrown through Qt's event loop ("terminate called", exit
    // 134), and the CSV ended inside a row. It stops, says where and why, and both files end
    // at whole lines and records.
    void aFullDiskStopsTheRecordingCleanly() {
        const auto board = startBoard(
            {"--protocol", "native", "--rate", "1000", "--duration", "20", "--wait-for-reader"});
        QTemporaryDir dir;
        const QString name = dir.filePath("full");
        QProcess rec;
        rec.setChildProcessModifier([] {
            ::signal(SIGXFSZ, SIG_IGN);  // a write past the limit fails with EFBIG
            const rlimit limit{64 * 1024, 64 * 1024};
            ::setrlimit(RLIMIT_FSIZE, &limit);
        });
        QProcessEnvironment env = QProcessEnvironment::systemEnvironment();
        env.insert("LC_ALL", "C");  // strerror's words
        rec.setProcessEnvironment(env);
        rec.start(IMUWB_CLI,
                  {"record", "--port", board->path, "--seconds", "4", "-o", name, "--json"});
        QVERIFY(rec.waitForFinished(30000));
        const QString err = QString::fromUtf8(rec.readAllStandardError());
        QCOMPARE(rec.exitStatus(), QProcess::NormalExit);
        QVERIFY2(rec.exitCode() == 1, qPrintable(QString::number(rec.exitCode()) + " " + err));
        QVERIFY2(
            err.contains("full.csv: File too large") || err.contains("full.raw: File too large"),
            qPrintable(err));
        QVERIFY2(err.contains("the recording stopped"), qPrintable(err));
        QVERIFY2(!err.contains("terminate called"), qPrintable(err));
        QFile csv(name + ".csv");
        QVERIFY(csv.open(QIODevice::ReadOnly));
        const QByteArray text = csv.readAll();
        QVERIFY(text.endsWith('\n'));
        const Session s = io::readSessionCsv((name + ".csv").toStdString());
        QVERIFY2(s.samples.size() > 100, qPrintable(QString::number(s.samples.size())));
        QVERIFY2(err.contains(
                     QString("the %1 samples written before it are kept").arg(s.samples.size())),
                 qPrintable(err));
        const QJsonObject r = QJsonDocument::fromJson(rec.readAllStandardOutput()).object();
        QCOMPARE(r["samples"].toInt(), static_cast<int>(s.samples.size()));
        // The raw file holds the same reads: its replay is the CSV again.
        QProcess replay;
        replay.start(IMUWB_CLI, {"replay", name + ".raw", "-o", name + "-replayed.csv"});
        QVERIFY(replay.waitForFinished(30000));
        QCOMPARE(replay.exitCode(), 0);
        QCOMPARE(io::readSessionCsv((name + "-replayed.csv").toStdString()).samples.size(),
                 s.samples.size());
        const device::RawRecording raw = device::readRawRecording((name + ".raw").toStdString());
        QCOMPARE(raw.truncated_tail_bytes, std::size_t{0});
        QVERIFY(!raw.records.empty());
        board->process.kill();
        board->process.waitForFinished();
    }

    // --wait-for-reader waited for nothing: poll() returns at once with POLLHUP, and its 1000
    // tries took a millisecond. A reader that came 1.5 s late lost over a thousand samples.
    void theBoardWaitsForItsReader() {
        QTemporaryDir dir;
        auto board = startBoard(
            {"--protocol", "native", "--rate", "500", "--duration", "2", "--wait-for-reader"});
        QTest::qWait(1500);
        const QJsonObject r = record(board->path, dir.filePath("rec"), 3.0);
        QCOMPARE(r["lost"].toInt(), 0);
        QVERIFY2(r["samples"].toInt() >= 999, qPrintable(QString::number(r["samples"].toInt())));
        board->process.waitForFinished(5000);
    }

    // A new user's walk: an ArduPilot board recorded over MAVLink, `calibrate gyro` on the
    // recording and `export`: the profile went out as the board's calibration, though
    // ArduPilot streams its readings corrected by its stored calibration (a residual, which
    // written to the board replaces that calibration). The recording says what its HEARTBEAT
    // said, and export refuses the fit; a generic autopilot's (a board's own firmware) exports.
    void anAutopilotsCorrectedStreamIsNotTheBoardsCalibration() {
        QTemporaryDir dir;
        for (const QString autopilot : {"ardupilot", "generic"}) {
            const auto board =
                startBoard({"--pty", "--protocol", "mavlink", "--autopilot", autopilot,
                            "--scenario", "static", "--rate", "100", "--wait-for-reader"});
            const QString name = dir.filePath(autopilot);
            QString err;
            record(board->path, name, 3.0, {}, &err);
            board->process.terminate();
            board->process.waitForFinished(5000);
            const Session recorded = io::readSessionCsv((name + ".csv").toStdString());
            const std::string* by = recorded.findMetadata("gyroscope_logged_corrected_by");
            QProcess cal;
            cal.start(IMUWB_CLI, {"calibrate", "gyro", name + ".csv", "-o", name + ".json"});
            QVERIFY(cal.waitForFinished(30000));
            const QString warned = QString::fromUtf8(cal.readAllStandardError());
            QVERIFY2(cal.exitCode() == 0, qPrintable(warned));
            QProcess exp;
            exp.start(IMUWB_CLI,
                      {"export", name + ".json", "--format", "c-header", "-o", name + ".h"});
            QVERIFY(exp.waitForFinished(30000));
            const QString refused = QString::fromUtf8(exp.readAllStandardError());
            if (autopilot == "ardupilot") {
                QVERIFY2(
                    by && by->find("ArduPilot streams its sensors corrected") != std::string::npos,
                    by ? by->c_str() : "no gyroscope_logged_corrected_by");
                QVERIFY2(warned.contains("readings were logged corrected"), qPrintable(warned));
                QVERIFY2(exp.exitCode() != 0 &&
                             refused.contains("ArduPilot streams its sensors corrected"),
                         qPrintable(refused));
                QVERIFY(!QFile::exists(name + ".h"));
                // Its raw bytes replayed through the decoders say it as well.
                QProcess replay;
                replay.start(IMUWB_CLI, {"replay", name + ".raw", "-o", name + "-replayed.csv"});
                QVERIFY(replay.waitForFinished(30000));
                QCOMPARE(replay.exitCode(), 0);
                const Session replayed = io::readSessionCsv((name + "-replayed.csv").toStdString());
                const std::string* again =
                    replayed.findMetadata("magnetometer_logged_corrected_by");
                QVERIFY(again && *again == *by);
            } else {
                QVERIFY2(!by, by ? by->c_str() : "");
                QVERIFY2(exp.exitCode() == 0, qPrintable(refused));
                QVERIFY(QFile::exists(name + ".h"));
            }
        }
    }

    // A board whose stream says who it is (MAVLink AUTOPILOT_VERSION): the manifest names it.
    void theManifestHoldsTheIdentityAStreamSends() {
        const auto board = startBoard({"--pty", "--protocol", "mavlink", "--serial-number",
                                       "5eed0042", "--rate", "200", "--wait-for-reader"});
        QTemporaryDir dir;
        const QString session = dir.filePath("bench");
        QProcess rec;
        rec.start(IMUWB_CLI,
                  {"record", "--port", "fc=" + board->path, "--seconds", "2", "-o", session});
        QVERIFY(rec.waitForFinished(30000));
        board->process.terminate();
        board->process.waitForFinished(5000);
        QVERIFY2(rec.exitCode() == 0, rec.readAllStandardError().constData());
        const io::SessionManifest m = io::readManifest(session.toStdString() + "/manifest.json");
        QCOMPARE(QString::fromStdString(m.devices.at(0).identity),
                 QString("mavlink-uid:000000005eed0042"));
    }

    // A new user's walk: a board and a reference device recorded for 4 s (too short to align
    // their clocks, so the manifest says "refused"), and `evaluate` scored the filter against
    // the board's own in-stream attitude as if it were the reference, without a word. A
    // reference that could not be aligned is no reference: the session opens without one, and
    // evaluate refuses with the reason.
    void aReferenceThatCouldNotBeAlignedIsNotScored() {
        auto board = startBoard({"--pty", "--protocol", "native", "--scenario", "static",
                                 "--sensor", "calibrated", "--reference-device", "xsens",
                                 "--wait-for-reader", "--duration", "30"});
        const QString board_pty = board->path;
        QString reference_pty;
        while (!board->process.canReadLine() && board->process.waitForReadyRead(10000)) {
        }
        reference_pty = QString::fromUtf8(board->process.readLine()).trimmed();
        QVERIFY2(reference_pty.startsWith("/dev/"), qPrintable(reference_pty));
        QTemporaryDir dir;
        const QString session = dir.filePath("short");
        QProcess rec;
        rec.start(IMUWB_CLI,
                  {"record", "--port", "board=" + board_pty, "--port", "ref=" + reference_pty,
                   "--reference", "ref", "--seconds", "4", "-o", session});
        QVERIFY(rec.waitForFinished(60000));
        board->process.kill();
        board->process.waitForFinished(5000);
        QVERIFY2(rec.exitCode() == 0, rec.readAllStandardError().constData());
        const io::SessionManifest m = io::readManifest(session.toStdString() + "/manifest.json");
        QVERIFY(m.alignment("ref") && !m.alignment("ref")->refused.empty());
        // The board's stream carries an attitude of its own (the simulated board's truth).
        const Session board_alone =
            io::readSessionCsv(session.toStdString() + "/" + m.board().csv());
        QVERIFY(!board_alone.reference.empty());
        const Session opened = io::loadSession(session.toStdString());
        QVERIFY(opened.reference.empty());
        // The GUI's replay says why it has none ("replaying ... (reference: none: ...)").
        device::ReplaySession replay;
        replay.open(session);
        QVERIFY2(QString::fromStdString(replay.referenceDescription())
                     .startsWith("none: the reference device ref (xsens on "),
                 replay.referenceDescription().c_str());
        QProcess evaluate;
        evaluate.start(IMUWB_CLI, {"evaluate", session, "--json"});
        QVERIFY(evaluate.waitForFinished(60000));
        const QString err = QString::fromUtf8(evaluate.readAllStandardError());
        QCOMPARE(evaluate.exitCode(), 1);
        QVERIFY(evaluate.readAllStandardOutput().isEmpty());
        QVERIFY2(err.contains("the reference device ref (xsens on " + reference_pty +
                              ") was not aligned with the board") &&
                     err.contains("at least 12.0 s are needed"),
                 qPrintable(err));
    }

    // Issue 16, points 1, 3 and 5: the board and a reference device (Xsens MTData2 at 100 Hz,
    // clock 250 ms ahead and 50 ppm fast, mounted at rpy 3, -2, 10 deg, heading 5 deg off)
    // recorded together into one multi-device session; the manifest holds the alignment, the
    // clock between the devices' own clocks within 1 ms, and evaluate compares with the aligned
    // reference.
    void twoDevicesAreRecordedIntoOneSession() {
        const auto board = startBoardWithReference();
        QVERIFY2(board->reference_pty.startsWith("/dev/"), qPrintable(board->reference_pty));
        const QString& board_pty = board->board_pty;
        const QString& reference_pty = board->reference_pty;
        QTemporaryDir dir;
        const QString session = dir.filePath("bench");
        QProcess rec;
        rec.start(IMUWB_CLI,
                  {"record", "--port", "board=" + board_pty, "--port", "xsens=" + reference_pty,
                   "--reference", "xsens", "--seconds", "12", "-o", session});
        QVERIFY(rec.waitForFinished(60000));
        board->process.terminate();
        board->process.waitForFinished(5000);
        const QByteArray out = rec.readAllStandardOutput();
        QVERIFY2(rec.exitCode() == 0, rec.readAllStandardError().constData());
        qInfo("%s", out.constData());
        const io::SessionManifest m = io::readManifest(session.toStdString() + "/manifest.json");
        QCOMPARE(m.devices.size(), std::size_t{2});
        QCOMPARE(QString::fromStdString(m.board().name), QString("board"));
        const io::StoredAlignment* a = m.alignment("xsens");
        QVERIFY(a);
        QVERIFY2(a->refused.empty(), a->refused.c_str());
        // The simulated reference: t_ref = t_board (1 + 50e-6) + 0.25, both clocks sent.
        const double board_clock_t0 = a->clock_t0_s + *m.board().device_clock_at_first_sample_s;
        const double true_offset = 0.25 + 50e-6 * board_clock_t0;
        qInfo("device clock offset %.3f ms (true %.3f), sigma %.3f ms, drift %.1f ppm",
              1e3 * a->device_clock_offset_s, 1e3 * true_offset, 1e3 * a->clock_offset_sigma_s,
              1e6 * a->clock_drift);
        QVERIFY(std::abs(a->device_clock_offset_s - true_offset) < 1e-3);
        const Quat mounting =
            quatFromEuler({3.0 * kRadPerDeg, -2.0 * kRadPerDeg, 10.0 * kRadPerDeg});
        QVERIFY(a->reference_to_board.angularDistance(mounting) < 0.1 * kRadPerDeg);
        QVERIFY(std::abs(a->heading_offset_rad - 5.0 * kRadPerDeg) < 0.1 * kRadPerDeg);
        // Both devices' host times count from the session's start.
        QVERIFY(*m.devices[0].first_sample_host_s < 1.0);
        QVERIFY(*m.devices[1].first_sample_host_s < 1.0);
        // The session opens as the board's, with the aligned reference as its reference.
        const Session opened = io::loadSession(session.toStdString());
        QVERIFY(opened.findMetadata("reference"));
        QVERIFY2(QString::fromStdString(*opened.findMetadata("reference")).contains("aligned"),
                 opened.findMetadata("reference")->c_str());
        QProcess evaluate;
        evaluate.start(IMUWB_CLI, {"evaluate", session, "--filter", "robust", "--json"});
        QVERIFY(evaluate.waitForFinished(60000));
        QVERIFY2(evaluate.exitCode() == 0, evaluate.readAllStandardError().constData());
        const QByteArray e = evaluate.readAllStandardOutput();
        const QJsonObject row = QJsonDocument::fromJson(e.split('\n').front()).object();
        QCOMPARE(row["reference"].toString(), QString("reference"));
        // The board's truth says 0.03 deg (aReferenceDeviceOnASecondPortIsAligned).
        QVERIFY2(row["total_rmse_deg"].toDouble() < 0.1, e.left(300).constData());
        // replay: every device's raw bytes through its decoder again, into a new session.
        const QString again = dir.filePath("again");
        QProcess replay;
        replay.start(IMUWB_CLI, {"replay", session, "-o", again});
        QVERIFY(replay.waitForFinished(60000));
        QVERIFY2(replay.exitCode() == 0, replay.readAllStandardError().constData());
        for (const char* name : {"board", "xsens"}) {
            const Session a = io::readSessionCsv(session.toStdString() + "/" + name + ".csv");
            const Session b = io::readSessionCsv(again.toStdString() + "/" + name + ".csv");
            QCOMPARE(b.samples.size(), a.samples.size());
        }
        QVERIFY(io::readManifest(again.toStdString() + "/manifest.json").alignment("xsens"));
        QProcess onto_itself;
        onto_itself.start(IMUWB_CLI, {"replay", session, "-o", session});
        QVERIFY(onto_itself.waitForFinished(60000));
        QCOMPARE(onto_itself.exitCode(), 2);
    }

    // Issue 16, point 6 at a lower rate (4 x 1 kHz is bench/boards_at_once.sh): four boards at
    // once, one multi-device record, each device in its own thread, nothing lost on any.
    void fourBoardsAtOnceLoseNothing() {
        std::vector<std::unique_ptr<Board>> boards;
        QStringList args{"record"};
        for (int i = 1; i <= 4; ++i) {
            boards.push_back(startBoard({"--protocol", "native", "--rate", "250", "--duration", "6",
                                         "--seed", QString::number(i), "--wait-for-reader"}));
            args << "--port" << QString("b%1=%2").arg(i).arg(boards.back()->path);
        }
        QTemporaryDir dir;
        QProcess rec;
        rec.start(IMUWB_CLI,
                  args + QStringList{"--seconds", "3", "-o", dir.filePath("bench"), "--json"});
        QVERIFY(rec.waitForFinished(30000));
        QVERIFY2(rec.exitCode() == 0, rec.readAllStandardError().constData());
        const QJsonArray recorded =
            QJsonDocument::fromJson(rec.readAllStandardOutput()).object()["recorded"].toArray();
        QCOMPARE(recorded.size(), 4);
        for (const auto& d : recorded) {
            const QJsonObject o = d.toObject();
            QCOMPARE(o["lost"].toInt(), 0);
            QCOMPARE(o["rejected_frames"].toInt(), 0);
            QVERIFY2(o["samples"].toInt() > 600, qPrintable(QString::number(o["samples"].toInt())));
        }
        for (auto& b : boards) {
            b->process.kill();
            b->process.waitForFinished();
        }
    }

    void droppedFramesAreCountedAsLost() {
        QTemporaryDir dir;
        auto board =
            startBoard({"--rate", "500", "--drop", "0.05", "--duration", "4", "--wait-for-reader"});
        const QJsonObject r = record(board->path, dir.filePath("rec"), 2.0);
        const double lost = r["lost"].toDouble(), samples = r["samples"].toDouble();
        QVERIFY2(lost > 0.02 * (lost + samples) && lost < 0.09 * (lost + samples),
                 qPrintable(QString("%1 lost of %2").arg(lost).arg(lost + samples)));
        QCOMPARE(r["rejected_frames"].toInt(), 0);
        board->process.kill();
        board->process.waitForFinished();
    }

    void unpluggedBoardIsReportedAndTheRecordingStaysValid() {
        QTemporaryDir dir;
        auto board =
            startBoard({"--protocol", "native", "--rate", "200", "--disconnect-after", "1"});
        QString err;
        const QJsonObject r = record(board->path, dir.filePath("rec"), 2.5, {}, &err);
        QVERIFY2(err.contains("disconnected"), qPrintable(err));
        QVERIFY(r["samples"].toInt() > 100);
        const Session s = io::readSessionCsv(dir.filePath("rec.csv").toStdString());
        QCOMPARE(static_cast<int>(s.samples.size()), r["samples"].toInt());
        board->process.waitForFinished();
    }

    // Issue 16, point 5: the board and a simulated Xsens mounted beside it, each on its own
    // pty, recorded by two processes and aligned afterwards: the mounting and the heading
    // offset come back within 0.1 deg, the drift within 20 ppm, and the EKF against the aligned
    // reference scores what it scores against the truth within 0.1 deg (it was 0.67 against
    // 0.03 deg before the gyro rates were stamped at their intervals' midpoints).
    void aReferenceDeviceOnASecondPortIsAligned() {
        const auto board = startBoardWithReference();
        QVERIFY2(board->reference_pty.startsWith("/dev/"), qPrintable(board->reference_pty));
        const QString& board_pty = board->board_pty;
        const QString& reference_pty = board->reference_pty;
        QTemporaryDir dir;
        QProcess reference_rec, board_rec;
        reference_rec.start(IMUWB_CLI, {"record", "--port", reference_pty, "--seconds", "14", "-o",
                                        dir.filePath("ref")});
        board_rec.start(IMUWB_CLI, {"record", "--port", board_pty, "--seconds", "13", "-o",
                                    dir.filePath("board")});
        QVERIFY(board_rec.waitForFinished(40000));
        QVERIFY(reference_rec.waitForFinished(40000));
        board->process.terminate();
        board->process.waitForFinished(5000);
        QProcess align;
        align.start(IMUWB_CLI,
                    {"align", dir.filePath("board.csv"), dir.filePath("ref.csv"), "--json"});
        QVERIFY(align.waitForFinished(60000));
        const QByteArray out = align.readAllStandardOutput();
        QVERIFY2(align.exitCode() == 0, align.readAllStandardError().constData());
        const QJsonObject a = QJsonDocument::fromJson(out).object();
        qInfo("%s", out.constData());
        const auto rpy = a.value("mounting_rpy_deg").toArray();
        QCOMPARE(rpy.size(), 3);
        const double expected[3] = {3.0, -2.0, 10.0};
        for (int i = 0; i < 3; ++i)
            QVERIFY2(std::abs(rpy[i].toDouble() - expected[i]) < 0.1,
                     qPrintable(QString("axis %1: %2").arg(i).arg(rpy[i].toDouble())));
        QVERIFY(std::abs(a.value("clock_drift_ppm").toDouble() - 50.0) < 20.0);
        QVERIFY(a.value("clock_offset_sigma_ms").toDouble() < 1.0);
        QVERIFY2(std::abs(a.value("heading_offset_deg").toDouble() - 5.0) < 0.1,
                 qPrintable(QString::number(a.value("heading_offset_deg").toDouble())));
        // The same filter against the board's own truth (sent in its native frames).
        const Session recorded = io::readSessionCsv(dir.filePath("board.csv").toStdString());
        const auto filter = makeFilter("robust");
        const std::vector<Quat> estimate = runFilter(*filter, recorded.samples);
        double sum = 0.0;
        std::size_t n = 0;
        for (std::size_t k = 0; k < estimate.size(); ++k) {
            if (isMissing(estimate[k]) || k >= recorded.reference.size() ||
                isMissing(recorded.reference[k]))
                continue;
            const double e = orientationError(estimate[k], recorded.reference[k]).total_rad *
                             180.0 / 3.14159265358979323846;
            sum += e * e;
            ++n;
        }
        QVERIFY(n > 1000);
        const double truth_rmse = std::sqrt(sum / static_cast<double>(n));
        const double aligned_rmse = a.value("rmse_against_aligned_reference_deg").toDouble();
        qInfo("robust EKF: RMSE %.3f deg against the aligned reference, %.3f deg against the truth",
              aligned_rmse, truth_rmse);
        // Issue 16, point 5: with the alignment, the reference tells the same as the truth.
        QVERIFY2(
            std::abs(aligned_rmse - truth_rmse) < 0.1,
            qPrintable(QString("aligned %1 deg, truth %2 deg").arg(aligned_rmse).arg(truth_rmse)));
    }
};

QTEST_GUILESS_MAIN(TestDeviceLink)
#include "test_device_link.moc"
