// SPDX-License-Identifier: GPL-3.0-or-later
// Writes that cannot fail silently and arguments that cannot hang (issue 14, points 4 and 5),
// each case as it was measured: on a full disk outputs were replaced by an empty or cut file
// while the command printed "wrote" and exited 0; `-o /dev/full` exited 0 (and, run as root,
// replaced the device node by a file); `-o` equal to the input destroyed it; `--seconds nan`,
// `--speed 1e-9` hung; `record --port /nonexistent` exited 0.
#include <sys/mount.h>
#include <sys/stat.h>
#include <unistd.h>

#include <QDir>
#include <QFile>
#include <QFileInfo>
#include <QJsonDocument>
#include <QJsonObject>
#include <QRegularExpression>
#include <QTemporaryDir>
#include <QtTest>

#include "cli_run.h"

using imuwb::test_support::cli;
using imuwb::test_support::Run;

namespace {

QByteArray contents(const QString& path) {
    QFile f(path);
    return f.open(QIODevice::ReadOnly) ? f.readAll() : QByteArray();
}

bool isCharacterDevice(const char* path) {
    struct stat s {};
    return ::stat(path, &s) == 0 && S_ISCHR(s.st_mode);
}

}  // namespace

class TestCliOutputs : public QObject {
    Q_OBJECT
  private slots:
    void initTestCase() {
        QVERIFY(dir_.isValid());
        session_ = dir_.filePath("s.csv");
        QCOMPARE(cli({"simulate", "--scenario", "six-pose", "-o", session_}).code, 0);
        profile_ = dir_.filePath("p.json");
        QCOMPARE(cli({"calibrate", "accel", session_, "-o", profile_}).code, 0);
    }

    void devFullIsAFailedWriteAndStaysADevice() {
        const Run r =
            cli({"simulate", "--scenario", "static", "--duration", "1", "-o", "/dev/full"});
        QVERIFY2(r.code != 0, qPrintable(r.out));
        QVERIFY2(r.err.contains("/dev/full") && r.err.contains("No space left on device"),
                 qPrintable(r.err));
        QVERIFY(!r.out.contains("wrote"));
        QVERIFY(isCharacterDevice("/dev/full"));
        const Run e = cli({"export", profile_, "--format", "c-header", "-o", "/dev/full"});
        QVERIFY2(e.code != 0 && e.err.contains("No space left on device"), qPrintable(e.err));
    }

    // A 64 KiB tmpfs filled up: every output fails with the reason and leaves no file, even
    // outputs far smaller than a write buffer. Needs the right to mount (root in CI's container).
    void aFullFileSystemFailsEveryOutputAndLeavesNoFile() {
        QTemporaryDir mountpoint;
        const QByteArray where = mountpoint.path().toLocal8Bit();
        if (::mount("tmpfs", where.constData(), "tmpfs", 0, "size=64k") != 0)
            QSKIP("cannot mount a tmpfs here (needs root)");
        struct Unmount {
            QByteArray at;
            ~Unmount() { ::umount(at.constData()); }
        } unmount{where};
        {
            QFile fill(mountpoint.filePath("fill"));
            QVERIFY(fill.open(QIODevice::WriteOnly));
            const QByteArray block(1024, 'x');
            while (fill.write(block) == block.size() && fill.flush()) {
            }
        }
        const QString csv = mountpoint.filePath("s.csv"), header = mountpoint.filePath("p.h");
        Run r = cli({"simulate", "--scenario", "static", "--duration", "5", "-o", csv});
        QVERIFY2(r.code != 0 && r.err.contains("No space left on device"), qPrintable(r.err));
        QVERIFY(!QFile::exists(csv));
        r = cli({"export", profile_, "--format", "c-header", "-o", header});
        QVERIFY2(r.code != 0 && r.err.contains("No space left on device"), qPrintable(r.err));
        QVERIFY(!QFile::exists(header));
        QCOMPARE(QDir(mountpoint.path()).entryList(QDir::Files | QDir::Hidden).size(), 1);
    }

    void anOutputOverItsInputIsRefused() {
        const QByteArray before = contents(session_), profile_before = contents(profile_);
        const QString other_spelling = dir_.path() + "/./s.csv";
        const QList<QStringList> runs = {
            {"estimate", session_, "-o", session_},
            {"convert", session_, "-o", other_spelling},
            {"calibrate", "accel", session_, "-o", session_},
            {"export", profile_, "--format", "c-header", "-o", profile_},
            {"estimate", session_, "--calibration", profile_, "-o", profile_},
        };
        for (const QStringList& args : runs) {
            const Run r = cli(args);
            QVERIFY2(r.code != 0, qPrintable(args.join(' ')));
            QVERIFY2(r.err.contains("is the input"), qPrintable(args.join(' ') + ": " + r.err));
        }
        QCOMPARE(contents(session_), before);
        QCOMPARE(contents(profile_), profile_before);
    }

    void numericOptionsAreFiniteAndInRange() {
        const struct {
            QStringList args;
            const char* message;
        } cases[] = {
            {{"record", "--port", "/dev/null", "--seconds", "nan", "-o", dir_.filePath("r")},
             "--seconds: must be a finite number"},
            {{"record", "--port", "/dev/null", "--seconds", "-1", "-o", dir_.filePath("r")},
             "--seconds: -1 is outside 0..604800"},
            {{"record", "--port", "/dev/null", "--seconds", "1e12", "-o", dir_.filePath("r")},
             "is outside 0..604800"},
            {{"record", "--port", "/dev/null", "--mavlink-system", "0", "-o", dir_.filePath("r")},
             "--mavlink-system: 0 is outside 1..255"},
            {{"replay", dir_.filePath("none.raw"), "--speed", "1e-9"}, "is outside 0.001..1e+06"},
        };
        for (const auto& c : cases) {
            const Run r = cli(c.args, 20000);
            QCOMPARE(r.code, 2);
            QVERIFY2(r.err.contains(c.message), qPrintable(c.args.join(' ') + ": " + r.err));
        }
    }

    // Issue 15, point 8: every command answered --help with "unknown option --help" and exit 2.
    // Now it prints its usage and exits 0, and the usage names every option the README's CLI
    // table gives the command (the two must agree).
    void everyCommandAnswersHelpWithTheOptionsTheReadmeLists() {
        const Run list = cli({"help"}, 20000);
        QCOMPARE(list.code, 0);
        QStringList commands;
        for (const QString& line : list.out.split('\n'))
            if (line.startsWith("  ")) commands << line.trimmed().section(' ', 0, 0);
        QVERIFY(commands.size() >= 15);
        QFile readme(IMUWB_README);
        QVERIFY(readme.open(QIODevice::ReadOnly));
        const QString text = QString::fromUtf8(readme.readAll());
        const QString table = text.section("## The CLI", 1).section("\n## ", 0, 0);
        for (const QString& command : commands) {
            for (const char* flag : {"--help", "-h"}) {
                const Run r = cli({command, flag}, 20000);
                QCOMPARE(r.code, 0);
                QVERIFY2(r.out.startsWith("usage: imu-workbench-cli " + command),
                         qPrintable(r.out));
            }
            const Run help = cli({command, "--help"}, 20000);
            for (const QString& row : table.split('\n')) {
                if (!row.startsWith("| `" + command + " ") && row != "| `" + command + "` |")
                    continue;
                const QString usage = row.section('`', 1, 1);
                const QRegularExpression option("--[a-z][a-z0-9-]*");
                for (auto m = option.globalMatch(usage); m.hasNext();) {
                    const QString o = m.next().captured(0);
                    QVERIFY2(help.out.contains(o),
                             qPrintable(command + ": the README lists " + o + ", --help does not"));
                }
            }
        }
    }

    // Measured: `convert x.raw` answered "unsupported input '.raw'", though `record` wrote it;
    // the refusal says what a .raw is and which command decodes it.
    void aRawRecordingIsPointedToReplay() {
        const QString raw = dir_.filePath("rec.raw");
        {
            QFile f(raw);
            QVERIFY(f.open(QIODevice::WriteOnly));
            f.write("IMUWB-RAW 1\n");
        }
        for (const QStringList& args : {QStringList{"convert", raw, "-o", dir_.filePath("out.csv")},
                                        QStringList{"evaluate", raw}}) {
            const Run r = cli(args);
            QVERIFY2(r.code != 0, qPrintable(r.out));
            QVERIFY2(r.err.contains("replay " + raw + " -o NAME") && r.err.contains("bytes"),
                     qPrintable(r.err));
        }
        QVERIFY(!QFile::exists(dir_.filePath("out.csv")));
    }

    // Measured: `-o -` wrote a file named "-" in the working folder, where a user meant standard
    // output.
    void aDashIsNotAnOutputFile() {
        const QString here = QDir::currentPath();
        QVERIFY(QDir::setCurrent(dir_.path()));
        const Run r = cli({"simulate", "--scenario", "static", "--duration", "1", "-o", "-"});
        QVERIFY(QDir::setCurrent(here));
        QVERIFY2(r.code != 0, qPrintable(r.out));
        QVERIFY2(r.err.contains("-o -") && r.err.contains("standard output"), qPrintable(r.err));
        QVERIFY(!QFile::exists(dir_.filePath("-")));
    }

    void recordFromAPortThatNeverOpensFails() {
        const Run r = cli({"record", "--port", "/nonexistent/tty", "--seconds", "1", "-o",
                           dir_.filePath("never")},
                          20000);
        QCOMPARE(r.code, 1);
        QVERIFY2(r.err.contains("never connected to /nonexistent/tty"), qPrintable(r.err));
        // Nothing was recorded, so nothing is left: before, header-only never.raw and never.csv.
        QVERIFY(!QFile::exists(dir_.filePath("never.raw")));
        QVERIFY(!QFile::exists(dir_.filePath("never.csv")));
    }

    // Measured: `record -o nodir/sub/x` said only "nodir/sub/x.raw: No such file or directory",
    // as if the recording were missing; `simulate` names the folder that is not there.
    void aRecordingIntoAMissingFolderNamesTheFolder() {
        const QString name = dir_.filePath("nodir/sub/x");
        const Run r =
            cli({"record", "--port", "/nonexistent/tty", "--seconds", "1", "-o", name}, 20000);
        QCOMPARE(r.code, 1);
        QVERIFY2(r.err.contains(name + ".raw: cannot create a file in " +
                                dir_.filePath("nodir/sub") + ": no such folder"),
                 qPrintable(r.err));
        QVERIFY(!QFile::exists(dir_.filePath("nodir")));
    }

    // Measured: a `record` that never connected replaced an earlier recording of the same name
    // (177 711 and 617 148 bytes) by its two header-only files, and said nothing of it.
    void aRecordingIsNeverWrittenOver() {
        const QString name = dir_.filePath("keep");
        for (const char* ext : {".raw", ".csv"}) {
            QFile f(name + ext);
            QVERIFY(f.open(QIODevice::WriteOnly));
            f.write("an earlier recording\n");
        }
        const Run r =
            cli({"record", "--port", "/nonexistent/tty", "--seconds", "1", "-o", name}, 20000);
        QVERIFY2(r.code != 0, qPrintable(r.out));
        QVERIFY2(r.err.contains(name + ".raw") && r.err.contains("exists"), qPrintable(r.err));
        for (const char* ext : {".raw", ".csv"})
            QCOMPARE(contents(name + ext), QByteArray("an earlier recording\n"));
        // One of the two is enough: the pair is one recording.
        QVERIFY(QFile::remove(name + ".raw"));
        const Run half =
            cli({"record", "--port", "/nonexistent/tty", "--seconds", "1", "-o", name}, 20000);
        QVERIFY2(half.code != 0 && half.err.contains(name + ".csv"), qPrintable(half.err));
        QVERIFY(!QFile::exists(name + ".raw"));
        QCOMPARE(contents(name + ".csv"), QByteArray("an earlier recording\n"));
    }

    // Measured: a multi-device `record` whose ports never opened kept its folder with
    // manifest.json and header-only files, and every retry with the same -o was refused
    // ("already holds a session"). A recording that recorded nothing keeps nothing.
    void aMultiDeviceRecordingThatNeverConnectedKeepsNothing() {
        const QString folder = dir_.filePath("pair");
        const QStringList args = {"record",
                                  "--port",
                                  "board=/nonexistent/tty0",
                                  "--port",
                                  "ref=/nonexistent/tty1",
                                  "--reference",
                                  "ref",
                                  "--seconds",
                                  "1",
                                  "-o",
                                  folder};
        for (int attempt = 0; attempt < 2; ++attempt) {
            const Run r = cli(args, 20000);
            QCOMPARE(r.code, 1);
            QVERIFY2(r.err.contains("never connected to board (/nonexistent/tty0)") &&
                         r.err.contains("never connected to ref (/nonexistent/tty1)"),
                     qPrintable(r.err));
            QVERIFY2(!r.err.contains("already holds"), qPrintable(r.err));
            QVERIFY2(!QFile::exists(folder), qPrintable(QDir(folder).entryList().join(' ')));
        }
        // Every folder the run made goes, not only the last: -o new/nested/pair.
        {
            QStringList nested = args;
            nested.last() = dir_.filePath("new/nested/pair");
            const Run r = cli(nested, 20000);
            QCOMPARE(r.code, 1);
            QVERIFY2(!QFile::exists(dir_.filePath("new")),
                     qPrintable(QDir(dir_.filePath("new")).entryList().join(' ')));
            // ... and a parent that was there stays.
            QVERIFY(QDir().mkpath(dir_.filePath("kept")));
            nested.last() = dir_.filePath("kept/nested/pair");
            QCOMPARE(cli(nested, 20000).code, 1);
            QVERIFY(QFile::exists(dir_.filePath("kept")));
            QVERIFY(!QFile::exists(dir_.filePath("kept/nested")));
        }
        // A folder the user made is theirs: it stays, emptied of what the run wrote.
        QVERIFY(QDir().mkpath(folder));
        QCOMPARE(cli(args, 20000).code, 1);
        QVERIFY(QFile::exists(folder));
        QVERIFY2(QDir(folder).isEmpty(), qPrintable(QDir(folder).entryList().join(' ')));
        // A file in the way of one device's recording is refused before anything is written.
        {
            QFile stray(folder + "/ref.raw");
            QVERIFY(stray.open(QIODevice::WriteOnly));
            stray.write("someone's file\n");
        }
        const Run blocked = cli(args, 20000);
        QVERIFY2(blocked.code != 0 && blocked.err.contains("ref.raw"), qPrintable(blocked.err));
        QCOMPARE(QDir(folder).entryList(QDir::Files), QStringList{"ref.raw"});
        QCOMPARE(contents(folder + "/ref.raw"), QByteArray("someone's file\n"));
    }

    // Measured: a fit that failed its quality gate (exit 3, "gaps 30.88 >= 15") replaced a
    // profile that had passed, and a failed profile was exported (ArduPilot, C header, MotionCal)
    // and sent to a board ("verified"), exit 0, without a word of its failure.
    void aFailedFitNeitherReplacesAProfileNorLeavesUnsaid() {
        const QString good_session = dir_.filePath("tumble.csv"),
                      poor_session = dir_.filePath("tumble30.csv");
        QCOMPARE(
            cli({"simulate", "--scenario", "tumble", "--sensor", "raw", "-o", good_session}).code,
            0);
        QCOMPARE(cli({"simulate", "--scenario", "tumble", "--sensor", "raw", "--duration", "30",
                      "-o", poor_session})
                     .code,
                 0);
        const QString good = dir_.filePath("good.json");
        QCOMPARE(cli({"calibrate", "mag", good_session, "-o", good}).code, 0);
        const QByteArray before = contents(good);
        const Run over = cli({"calibrate", "mag", poor_session, "-o", good});
        QCOMPARE(over.code, 3);
        QCOMPARE(contents(good), before);
        QVERIFY2(over.err.contains(good) && over.err.contains("failed its quality gate") &&
                     over.err.contains("left as it was"),
                 qPrintable(over.err));
        QVERIFY(!over.out.contains("wrote"));
        // To a new file the failed fit is written, to be looked at, and says so.
        const QString poor = dir_.filePath("poor.json");
        const Run fresh = cli({"calibrate", "mag", poor_session, "-o", poor});
        QCOMPARE(fresh.code, 3);
        QVERIFY(QFile::exists(poor));
        // A failed fit may replace a failed fit.
        const Run again = cli({"calibrate", "mag", poor_session, "-o", poor});
        QCOMPARE(again.code, 3);
        QVERIFY2(again.out.contains("wrote") && !again.err.contains("left as it was"),
                 qPrintable(again.err));
        // The failed gate travels with the section it belongs to: a gyro fitted on top of the
        // failed magnetometer (--calibration) keeps its verdict (the review: it was dropped, and
        // the export then took the profile).
        const QString on_top = dir_.filePath("on_top.json");
        const Run gyro_on_top =
            cli({"calibrate", "gyro", poor_session, "--calibration", poor, "-o", on_top});
        QCOMPARE(gyro_on_top.code, 0);
        // ... and says so, though this run's fit passed (a review: exit 0 told nothing).
        QVERIFY2(gyro_on_top.err.contains("still records a failed quality gate") &&
                     gyro_on_top.err.contains("magnetometer"),
                 qPrintable(gyro_on_top.err));
        // Exports and sending refuse it, naming the gate, unless told to take it.
        const QString param = dir_.filePath("poor.param");
        for (const char* format : {"ardupilot", "c-header", "motioncal"}) {
            const Run e = cli({"export", QString(format) == "c-header" ? on_top : poor, "--format",
                               format, "-o", param});
            QVERIFY2(e.code == 1 && e.err.contains("failed its quality gate") &&
                         e.err.contains("magnetometer") && e.err.contains("--accept-failed"),
                     qPrintable(format + (": " + e.err)));
            QVERIFY(!QFile::exists(param));
        }
        const Run send = cli({"send-calibration", "--port", "/nonexistent/tty", poor}, 20000);
        QVERIFY2(send.code == 1 && send.err.contains("failed its quality gate") &&
                     !send.err.contains("never connected"),
                 qPrintable(send.err));
        const Run taken =
            cli({"export", poor, "--format", "ardupilot", "--accept-failed", "-o", param});
        QCOMPARE(taken.code, 0);
        QVERIFY2(taken.err.contains("failed its quality gate"), qPrintable(taken.err));
        QVERIFY2(contents(param).contains("failed its quality gate"), contents(param).constData());
        QCOMPARE(
            cli({"export", good, "--format", "ardupilot", "-o", dir_.filePath("good.param")}).code,
            0);
        // A new user's walk: evaluate and estimate applied a failed profile without a word. They
        // still apply it (to look at it is why it was written) and say so.
        for (const QStringList& applied :
             {QStringList{"evaluate", good_session, "--calibration", poor},
              QStringList{"estimate", good_session, "--calibration", poor, "-o",
                          dir_.filePath("est.csv")}}) {
            const Run r = cli(applied);
            QVERIFY2(r.code == 0 && r.err.contains(poor + " failed its quality gate") &&
                         r.err.contains("magnetometer"),
                     qPrintable(applied.first() + ": " + r.err));
        }
        QVERIFY(
            !cli({"evaluate", good_session, "--calibration", good}).err.contains("quality gate"));
    }

    // A new user's walk: `calibrate accel six.csv -o board.json` then `calibrate mag tumble.csv
    // -o board.json` left a profile with the magnetometer alone; the accelerometer section was
    // gone without a word (and `--calibration board.json -o board.json` was refused as "the
    // input"). A profile named by -o is now updated: its other sections are kept and said.
    void aProfileIsUpdatedNotReplaced() {
        const QString six = dir_.filePath("upd_six.csv"), tumble = dir_.filePath("upd_tumble.csv");
        QCOMPARE(cli({"simulate", "--scenario", "six-pose", "--sensor", "raw", "-o", six}).code, 0);
        QCOMPARE(cli({"simulate", "--scenario", "tumble", "--sensor", "raw", "-o", tumble}).code,
                 0);
        const QString board = dir_.filePath("upd_board.json");
        QCOMPARE(cli({"calibrate", "accel", six, "-o", board}).code, 0);
        const auto profile = [&] { return QJsonDocument::fromJson(contents(board)).object(); };
        const QJsonValue accel = profile()["accelerometer"];
        QVERIFY(accel.isObject());

        const Run mag = cli({"calibrate", "mag", tumble, "-o", board});
        QCOMPARE(mag.code, 0);
        QCOMPARE(profile()["accelerometer"], accel);
        QVERIFY(profile()["magnetometer"].isObject());
        QVERIFY2(mag.out.contains("kept from " + board + ": accelerometer"), qPrintable(mag.out));
        // The kept accelerometer is the one the magnetometer was aligned to.
        QVERIFY2(!mag.out.contains("alignment to the accelerometer not fitted"),
                 qPrintable(mag.out));
        const QJsonObject quality = profile()["quality"].toObject();
        QVERIFY(quality["accelerometer"].isObject() && quality["magnetometer"].isObject());
        // Each section says where it came from; the profile's `source` is the latest fit's.
        QCOMPARE(quality["accelerometer"]["source"]["file"].toString(),
                 QFileInfo(six).absoluteFilePath());
        QCOMPARE(quality["magnetometer"]["source"]["file"].toString(),
                 QFileInfo(tumble).absoluteFilePath());

        // The accelerometer fitted again: the kept magnetometer's alignment was fitted to the one
        // it replaces, which is said.
        const Run again = cli({"calibrate", "accel", six, "-o", board});
        QCOMPARE(again.code, 0);
        QVERIFY(profile()["magnetometer"].isObject());
        QVERIFY2(
            again.err.contains("magnetometer's alignment") && again.err.contains("calibrate mag"),
            qPrintable(again.err));
        // Naming it as the base as well is the same update, not "the input".
        const Run named = cli({"calibrate", "gyro", six, "--calibration", board, "-o", board});
        QCOMPARE(named.code, 0);
        QVERIFY(profile()["accelerometer"].isObject() && profile()["magnetometer"].isObject() &&
                profile()["gyroscope"].isObject());

        // A session's board is often only its port ("serial /dev/ttyACM0", renumbered by a
        // replug): one that differs is said and the profile keeps its board (a review: it was
        // refused). A --board that names another board is refused.
        const QString other = dir_.filePath("upd_other.json");
        QCOMPARE(cli({"calibrate", "accel", six, "--board", "left-arm", "-o", other}).code, 0);
        const Run mixed = cli({"calibrate", "mag", tumble, "-o", other});
        QVERIFY2(
            mixed.code == 0 && mixed.err.contains("left-arm") && mixed.err.contains("simulated"),
            qPrintable(mixed.err));
        QCOMPARE(QJsonDocument::fromJson(contents(other)).object()["board"].toString(),
                 QString("left-arm"));
        const QByteArray other_before = contents(other);
        const Run renamed = cli({"calibrate", "gyro", six, "--board", "right-arm", "-o", other});
        QVERIFY2(renamed.code == 1 && renamed.err.contains("left-arm") &&
                     renamed.err.contains("right-arm"),
                 qPrintable(renamed.err));
        QCOMPARE(contents(other), other_before);
        // Nor is a fit under another board rotation added to sections fitted under none (a
        // review: the profile then said px4:8 for an accelerometer fitted without it).
        const Run rotated =
            cli({"calibrate", "gyro", six, "--board-rotation", "px4:8", "-o", other});
        QVERIFY2(rotated.code == 2 && rotated.err.contains("px4:8") && rotated.err.contains("none"),
                 qPrintable(rotated.err));
        QCOMPARE(contents(other), other_before);
        // --calibration names another base: the profile at -o is replaced, and that is said.
        const Run replaced = cli({"calibrate", "gyro", six, "--calibration", board, "-o", other});
        QVERIFY2(replaced.code == 0 && replaced.err.contains(other + " is replaced"),
                 qPrintable(replaced.err));

        // A file there that is not a profile is not written over.
        const QString notes = dir_.filePath("upd_notes.json");
        {
            QFile f(notes);
            QVERIFY(f.open(QIODevice::WriteOnly));
            f.write("my notes\n");
        }
        const Run over = cli({"calibrate", "accel", six, "-o", notes});
        QVERIFY2(over.code == 1 && over.err.contains(notes) &&
                     over.err.contains("not a calibration profile"),
                 qPrintable(over.err));
        QCOMPARE(contents(notes), QByteArray("my notes\n"));
        // Nor is the simulator's truth, which is written as a profile.
        const QString truth = dir_.filePath("upd_six.truth.json");
        const QByteArray truth_before = contents(truth);
        const Run into_truth = cli({"calibrate", "accel", six, "-o", truth});
        QVERIFY2(into_truth.code == 1 && into_truth.err.contains("simulator's truth"),
                 qPrintable(into_truth.err));
        QCOMPARE(contents(truth), truth_before);
    }

    // A new user's walk: `calibrate all` on a session with one still pose said "only 1
    // distinct still pose" and not which of its three fits refused.
    void calibrateAllNamesTheFitThatRefused() {
        const QString still = dir_.filePath("all_static.csv");
        QCOMPARE(cli({"simulate", "--scenario", "static", "--duration", "20", "-o", still}).code,
                 0);
        const Run all = cli({"calibrate", "all", still, "-o", dir_.filePath("all.json")});
        QVERIFY2(all.code == 1 && all.err.contains("the accelerometer fit: only 1 distinct"),
                 qPrintable(all.err));
        QVERIFY(!QFile::exists(dir_.filePath("all.json")));
        // One fit asked for: its refusal needs no name.
        const Run accel = cli({"calibrate", "accel", still, "-o", dir_.filePath("all.json")});
        QVERIFY2(accel.code == 1 && !accel.err.contains("the accelerometer fit:"),
                 qPrintable(accel.err));
    }

  private:
    QTemporaryDir dir_;
    QString session_, profile_;
};

QTEST_GUILESS_MAIN(TestCliOutputs)
#include "test_cli_outputs.moc"
