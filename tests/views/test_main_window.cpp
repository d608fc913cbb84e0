// SPDX-License-Identifier: GPL-3.0-or-later
// The GUI as a user starts it: `imu-workbench --demo` starts the simulated board on a pty,
// connects, and shows the data; its screenshot is a real frame.
#include <pty.h>
#include <signal.h>
#include <termios.h>
#include <unistd.h>
#include <QFile>
#include <QImage>
#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <QProcess>
#include <QRegularExpression>
#include <QSettings>
#include <QTemporaryDir>
#include <QtTest>
#include <algorithm>
#include <vector>

namespace {
// "" when the GUI started with `args` refuses them (exit 2) in `words`, else what it did.
QString refusal(const QStringList& args, const QString& words) {
    QProcess refused;
    refused.start(IMUWB_GUI, args);
    if (!refused.waitForFinished(60000)) return args.join(' ') + ": still running";
    const QString err = QString::fromUtf8(refused.readAllStandardError());
    if (refused.exitCode() != 2 || !err.contains(words) || err.contains("usage:"))
        return args.join(' ') + ": exit " + QString::number(refused.exitCode()) + ", " + err;
    return {};
}
}  // namespace

class TestMainWindow : public QObject {
    Q_OBJECT
    // The GUIs started here keep their settings (window size, filters) in a folder of the
    // test's, not in the user's: a 1920 x 1080 run once made every later `--demo` open at that
    // size, and the 1 kHz bench measured 10 fps instead of 35.
    QTemporaryDir settings_;

  private slots:
    void initTestCase() {
        QVERIFY(settings_.isValid());
        qputenv("XDG_CONFIG_HOME", settings_.path().toUtf8());
    }

    // Measured: `--open F --calibration BAD.json --quit-after 4` showed a modal dialog and never
    // quit, printing nothing. Unattended, the error goes to stderr and the GUI exits 1.
    void aBadProfileUnattendedIsAnErrorOnStderrNotADialog() {
        if (qEnvironmentVariableIsEmpty("DISPLAY")) QSKIP("needs an X server: run under xvfb-run");
        QTemporaryDir dir;
        const QString bad = dir.filePath("bad.json");
        QFile f(bad);
        QVERIFY(f.open(QIODevice::WriteOnly));
        f.write(R"({"schema": "imu-workbench-calibration", "schema_version": 1,
                    "accelerometer": {"bias_mps2": {"value": [1e300, 0, 0], "sigma": [0, 0, 0]}}})");
        f.close();
        QProcess gui;
        gui.start(IMUWB_GUI, {"--calibration", bad, "--quit-after", "4"});
        QVERIFY2(gui.waitForFinished(30000), "the GUI did not quit: a modal dialog?");
        const QString err = QString::fromUtf8(gui.readAllStandardError());
        QCOMPARE(gui.exitCode(), 1);
        QVERIFY2(err.contains("Calibration profile") && err.contains("bad.json"), qPrintable(err));
    }

    // Issue 15, point 8: `imu-workbench --help` failed without a display.
    void helpNeedsNoDisplay() {
        QProcess gui;
        QProcessEnvironment env = QProcessEnvironment::systemEnvironment();
        env.remove("DISPLAY");
        env.remove("WAYLAND_DISPLAY");
        env.remove("QT_QPA_PLATFORM");
        gui.setProcessEnvironment(env);
        gui.start(IMUWB_GUI, {"--help"});
        QVERIFY(gui.waitForFinished(20000));
        QCOMPARE(gui.exitStatus(), QProcess::NormalExit);
        QCOMPARE(gui.exitCode(), 0);
        const QString out = QString::fromUtf8(gui.readAllStandardOutput());
        QVERIFY2(out.contains("--demo") && out.contains("--wizard"), qPrintable(out));
    }

    // Issue 15, point 9: SIGTERM to the GUI left the --demo board process running.
    void theDemoBoardEndsWithTheGuiOnSigterm() {
        if (qEnvironmentVariableIsEmpty("DISPLAY")) QSKIP("needs an X server: run under xvfb-run");
        QProcess gui;
        gui.start(IMUWB_GUI, {"--demo"});
        QVERIFY(gui.waitForStarted());
        const QString children = QString("/proc/%1/task/%1/children").arg(gui.processId());
        QString board_pid;
        QTRY_VERIFY_WITH_TIMEOUT(
            [&] {
                QFile f(children);
                if (!f.open(QIODevice::ReadOnly)) return false;
                board_pid = QString::fromUtf8(f.readAll()).trimmed().section(' ', 0, 0);
                return !board_pid.isEmpty();
            }(),
            20000);
        QVERIFY(QFile::exists("/proc/" + board_pid));
        QTest::qWait(1000);
        ::kill(static_cast<pid_t>(gui.processId()), SIGTERM);
        QVERIFY(gui.waitForFinished(10000));
        // A zombie still has /proc/PID until its parent reaps it: look at its state too.
        QTRY_VERIFY_WITH_TIMEOUT(
            [&] {
                QFile stat("/proc/" + board_pid + "/stat");
                if (!stat.open(QIODevice::ReadOnly)) return true;
                return QString::fromUtf8(stat.readAll()).section(')', 1).trimmed().startsWith('Z');
            }(),
            5000);
    }

    // For the docs' screenshots at 1200 x 800 and 1920 x 1080 (issue 15's targets); a size
    // outside 640x480 .. 7680x4320 is refused before any window opens, as is every number
    // option outside its range.
    void windowSizeIsTakenAndOptionsOutOfRangeRefused() {
        if (qEnvironmentVariableIsEmpty("DISPLAY")) QSKIP("needs an X server: run under xvfb-run");
        QTemporaryDir dir;
        const QString shot = dir.filePath("big.png");
        QProcess gui;
        gui.start(IMUWB_GUI,
                  {"--window-size", "1920x1080", "--quit-after", "1", "--screenshot", shot});
        QVERIFY(gui.waitForFinished(60000));
        QCOMPARE(gui.exitCode(), 0);
        QCOMPARE(QImage(shot).size(), QSize(1920, 1080));
        for (const char* bad : {"100x100", "1920", "1920x1080x3", "axb", "8000x1000"}) {
            const QString why = refusal({"--window-size", bad, "--quit-after", "1"},
                                        QString("--window-size %1 is not WxH within 640x480 .. "
                                                "7680x4320")
                                            .arg(bad));
            QVERIFY2(why.isEmpty(), qPrintable(why));
        }
        // Measured: `--demo --board-speed 0` answered with the simulated board's own words
        // ("--speed: 0 is outside 0.01..100" and the CLI's whole usage line), and `--seek 500`
        // on a 2 s file was taken as its end without a word. Each option is refused in its own
        // name, with its range, before anything starts.
        const QString session = dir.filePath("short.csv");
        gui.start(IMUWB_CLI,
                  {"simulate", "--scenario", "static", "--duration", "2", "-o", session});
        QVERIFY(gui.waitForFinished(30000) && gui.exitCode() == 0);
        const QList<QPair<QStringList, QString>> cases = {
            {{"--demo", "--board-speed", "0"}, "--board-speed 0 is outside 0.01..100"},
            // Measured: a word was "outside" the range, as if it were a number.
            {{"--demo", "--board-speed", "fast"},
             "--board-speed fast is not a number in 0.01..100"},
            {{"--open", session, "--seek", "abc"}, "--seek abc is not a number in 0..2 s"},
            {{"--demo", "--rate", "5000"}, "--rate 5000 is outside 1..1000 Hz"},
            {{"--open", session, "--seek", "500"}, "--seek 500 is outside 0..2 s"},
            {{"--open", session, "--seek", "-1"}, "--seek -1 is outside 0..2 s"},
            {{"--quit-after", "-3"}, "--quit-after -3 is outside 0..86400 s"},
            // Measured: without --open both were ignored, exit 0.
            {{"--seek", "1"}, "--seek needs --open FILE"},
            {{"--play"}, "--play needs --open FILE"},
            // Measured: an unknown option exited 1, every other refusal 2.
            {{"--bogus"}, "Unknown option 'bogus'"},
            {{"--open"}, "Missing value after '--open'"},
        };
        for (const auto& [args, words] : cases) {
            const QString why = refusal(QStringList{"--quit-after", "5"} + args, words);
            QVERIFY2(why.isEmpty(), qPrintable(why));
        }
    }

    // A new user's walk: "the GUI has no --port option", so a board (or a generator on a pty)
    // could not be opened from the command line, as MotionCal and PlotJuggler users do.
    void aPortOnTheCommandLineIsConnectedAtStart() {
        if (qEnvironmentVariableIsEmpty("DISPLAY")) QSKIP("needs an X server: run under xvfb-run");
        QProcess board;
        board.start(IMUWB_CLI, {"board", "--pty", "--wait-for-reader", "--protocol", "motioncal",
                                "--rate", "100", "--duration", "20"});
        QVERIFY(board.waitForReadyRead(10000));
        const QString pty = QString::fromUtf8(board.readLine()).trimmed();
        QTemporaryDir dir;
        const QString measured = dir.filePath("m.json");
        QProcess gui;
        gui.start(IMUWB_GUI, {"--port", pty, "--protocol", "motioncal", "--quit-after", "4",
                              "--measure", measured});
        QVERIFY(gui.waitForFinished(60000));
        QCOMPARE(gui.exitCode(), 0);
        board.kill();
        board.waitForFinished();
        QFile f(measured);
        QVERIFY(f.open(QIODevice::ReadOnly));
        const QJsonObject m = QJsonDocument::fromJson(f.readAll()).object();
        QVERIFY2(m["samples_shown"].toInt() > 100, qPrintable(QJsonDocument(m).toJson()));
        for (const auto& [args, words] : QList<QPair<QStringList, QString>>{
                 {{"--port", pty, "--protocol", "nmea"},
                  "--protocol nmea is not one of auto, native, "},
                 {{"--port", pty, "--demo"}, "give --port and --demo apart"}}) {
            const QString why = refusal(QStringList{"--quit-after", "5"} + args, words);
            QVERIFY2(why.isEmpty(), qPrintable(why));
        }
    }

    // A new user's walk: the GUI had no --baud, and its panel's default is 921600; a MotionCal
    // board on a USB-serial bridge runs at 115200 and a rate off the list (250000) could not be
    // chosen at all. The line's speed is read back from the pseudo-terminal the GUI opened.
    void theBaudOnTheCommandLineIsTheLinesSpeed() {
        if (qEnvironmentVariableIsEmpty("DISPLAY")) QSKIP("needs an X server: run under xvfb-run");
        for (const auto& [baud, expected] :
             QList<QPair<QString, speed_t>>{{"115200", B115200}, {"230400", B230400}}) {
            int master = -1, slave = -1;
            char name[256] = {};
            QVERIFY(::openpty(&master, &slave, name, nullptr, nullptr) == 0);
            ::close(slave);
            QProcess gui;
            gui.start(IMUWB_GUI, {"--port", name, "--protocol", "motioncal", "--baud", baud,
                                  "--quit-after", "4"});
            // TCGETS on the master answers with its slave's settings (Linux's pty driver).
            speed_t seen = 0;
            QTRY_VERIFY_WITH_TIMEOUT(
                [&] {
                    termios t{};
                    if (::tcgetattr(master, &t) == 0) seen = ::cfgetospeed(&t);
                    return seen == expected;
                }(),
                20000);
            QVERIFY(gui.waitForFinished(60000));
            QCOMPARE(gui.exitCode(), 0);
            ::close(master);
        }
        for (const auto& [args, words] : QList<QPair<QStringList, QString>>{
                 {{"--port", "/dev/null", "--baud", "40"},
                  "--baud 40 is outside 50..12000000 bit/s"},
                 {{"--port", "/dev/null", "--baud", "fast"},
                  "--baud fast is not a whole number in 50..12000000 bit/s"},
                 {{"--baud", "115200"}, "--baud needs --port PATH"}}) {
            const QString why = refusal(QStringList{"--quit-after", "5"} + args, words);
            QVERIFY2(why.isEmpty(), qPrintable(why));
        }
    }

    // Measured: after a --demo run the Connection panel offered the demo's pseudo-terminal
    // (/dev/pts/0, gone with the demo) as the port, beside a Connect button. The demo's port is
    // not remembered; a port the user chose is.
    void theDemosPortIsNotRemembered() {
        if (qEnvironmentVariableIsEmpty("DISPLAY")) QSKIP("needs an X server: run under xvfb-run");
        QTemporaryDir home;
        QProcessEnvironment env = QProcessEnvironment::systemEnvironment();
        env.insert("XDG_CONFIG_HOME", home.filePath("config"));
        const QString settings = home.filePath("config/imu-workbench/imu-workbench.conf");
        QDir().mkpath(home.filePath("config/imu-workbench"));
        {
            QFile f(settings);
            QVERIFY(f.open(QIODevice::WriteOnly));
            f.write("[link]\nport=/dev/ttyUSB7\nprotocol=mavlink\n");
        }
        QProcess gui;
        gui.setProcessEnvironment(env);
        gui.start(IMUWB_GUI, {"--demo", "--quit-after", "2"});
        QVERIFY(gui.waitForFinished(60000));
        QCOMPARE(gui.exitCode(), 0);
        const QSettings after(settings, QSettings::IniFormat);
        QCOMPARE(after.value("link/port").toString(), QString("/dev/ttyUSB7"));
        QCOMPARE(after.value("link/protocol").toString(), QString("mavlink"));
    }

    void demoConnectsToTheSimulatedBoardAndShowsData() {
        if (qEnvironmentVariableIsEmpty("DISPLAY")) QSKIP("needs an X server: run under xvfb-run");
        QDir().mkpath(IMUWB_SCREENSHOT_DIR);
        const QString shot = QString(IMUWB_SCREENSHOT_DIR) + "/main_window_demo.png";
        QFile::remove(shot);
        // With --measure too: its event timing read the name of a single-shot timer that had
        // deleted itself in its own event, and the GUI crashed when --screenshot's timer fired.
        QTemporaryDir dir;
        const QString measured = dir.filePath("measure.json");
        QProcess gui;
        gui.start(IMUWB_GUI,
                  {"--demo", "--quit-after", "5", "--screenshot", shot, "--measure", measured});
        QVERIFY(gui.waitForFinished(60000));
        const QString err = QString::fromUtf8(gui.readAllStandardError());
        QCOMPARE(gui.exitStatus(), QProcess::NormalExit);
        QCOMPARE(gui.exitCode(), 0);
        QFile json(measured);
        QVERIFY(json.open(QIODevice::ReadOnly));
        const QByteArray text = json.readAll();
        const QJsonObject report = QJsonDocument::fromJson(text).object();
        QVERIFY2(report.value("frames").toInt() > 0, text.constData());
        // Three times in loaded ctest runs no steady-state event was in the report: the serial
        // thread's events shared the GUI thread's nesting depth (test_event_timing). The report
        // and the GUI's stderr say what happened if it comes again.
        QVERIFY2(report.value("events_timed").toObject().value("steady").toInt() > 0,
                 qPrintable(QString::fromUtf8(text) + err));
        QVERIFY2(!report.value("slowest_events").toArray().isEmpty(),
                 qPrintable(QString::fromUtf8(text) + err));
        const auto m = QRegularExpression("(\\d+) samples shown").match(err);
        QVERIFY2(m.hasMatch(), qPrintable(err));
        QVERIFY2(m.captured(1).toInt() > 300, qPrintable(err));  // 200 Hz for about 4 s
        const auto first = QRegularExpression("first frame after (\\d+) ms").match(err);
        QVERIFY(first.hasMatch());
        QImage img(shot);
        QVERIFY(!img.isNull());
        QVERIFY(img.width() >= 800 && img.height() >= 600);
        // Not a blank frame: many distinct colours.
        std::vector<QRgb> colours;
        for (int y = 0; y < img.height(); y += 4)
            for (int x = 0; x < img.width(); x += 4) colours.push_back(img.pixel(x, y));
        std::sort(colours.begin(), colours.end());
        const auto distinct = std::unique(colours.begin(), colours.end()) - colours.begin();
        QVERIFY2(distinct > 50, qPrintable(QString::number(distinct)));
    }

    // Issue 16's two-device demo: the simulated board and a simulated reference on a second
    // port (Xsens: it carries a clock, so --board-speed 4 works), aligned live; the plots show
    // the filter against the aligned reference. Quitting used to crash (the reference handed
    // its held batches to plots already destroyed).
    void demoWithAReferenceDeviceShowsTheFilterAgainstTheAlignedReference() {
        if (qEnvironmentVariableIsEmpty("DISPLAY")) QSKIP("needs an X server: run under xvfb-run");
        QProcess gui;
        gui.start(IMUWB_GUI, {"--demo", "--reference-device", "xsens", "--board-speed", "4",
                              "--quit-after", "14"});
        QVERIFY(gui.waitForFinished(90000));
        const QString err = QString::fromUtf8(gui.readAllStandardError());
        QCOMPARE(gui.exitStatus(), QProcess::NormalExit);
        QVERIFY2(gui.exitCode() == 0, qPrintable(err));
        QVERIFY2(err.contains("reference device aligned: clock"), qPrintable(err));
        QVERIFY2(err.contains("mounting roll 3.00° pitch -2.00° yaw 10.00°") ||
                     err.contains("mounting roll 3.00° pitch -2.00° yaw 9.99°") ||
                     err.contains("mounting roll 2.99° pitch -2.00° yaw 10.00°"),
                 qPrintable(err));
        const auto m = QRegularExpression("aligned reference over the plots' window: ([0-9.]+) deg")
                           .match(err);
        QVERIFY2(m.hasMatch(), qPrintable(err));
        QVERIFY2(m.captured(1).toDouble() < 0.5, qPrintable(err));
        QProcess refused;
        refused.start(IMUWB_GUI, {"--reference-device", "xsens", "--quit-after", "1"});
        QVERIFY(refused.waitForFinished(30000));
        QCOMPARE(refused.exitCode(), 2);
    }
};

QTEST_GUILESS_MAIN(TestMainWindow)
#include "test_main_window.moc"
