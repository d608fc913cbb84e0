// SPDX-License-Identifier: GPL-3.0-or-later
// A bench of several boards in the GUI (issue 16, points 1, 6 and 7): two simulated boards on
// real pseudo-terminals added to the Bench dock, each decoded on its own, one identified by the
// serial number its MAVLink stream sends (AUTOPILOT_VERSION), one by the id the user gave; a
// wizard of its own on one board's stream, saving under that board's identity into a registry.
#include <QApplication>
#include <QSignalSpy>
#include <QTableWidget>
#include <QTemporaryDir>
#include <QtTest>

#include "imuwb/device/bench_connections.h"
#include "imuwb/device/demo_board.h"
#include "imuwb/registry/board_registry.h"
#include "imuwb/views/bench_panel.h"
#include "imuwb/views/calibration_wizard.h"

using namespace imuwb;
using namespace imuwb::views;

class TestBenchPanel : public QObject {
    Q_OBJECT
  private slots:
    void twoBoardsEachWithItsOwnStreamIdentityAndWizard() {
        device::DemoBoard mavlink_board, vectornav_board;
        const QString mavlink_pty = mavlink_board.start(
            IMUWB_CLI, {"--protocol", "mavlink", "--serial-number", "00c0ffee01", "--scenario",
                        "tumble", "--sensor", "raw", "--rate", "100", "--speed", "4",
                        "--no-reference", "--wait-for-reader"});
        QVERIFY2(!mavlink_pty.isEmpty(), qPrintable(mavlink_board.error()));
        const QString vectornav_pty = vectornav_board.start(
            IMUWB_CLI, {"--protocol", "vectornav", "--serial-number", "1234", "--scenario",
                        "tumble", "--rate", "100", "--no-reference", "--wait-for-reader"});
        QVERIFY2(!vectornav_pty.isEmpty(), qPrintable(vectornav_board.error()));

        device::BenchConnections boards;
        QTemporaryDir folder;
        BenchPanel panel(boards, [&] { return folder.path(); });
        panel.resize(700, 300);
        panel.show();
        QCOMPARE(panel.addBoard(mavlink_pty, "auto"), QString());
        QCOMPARE(panel.addBoard(vectornav_pty, "auto", "bench-board-7"), QString());
        // Refused, naming the input, and nothing added.
        QVERIFY(panel.addBoard(mavlink_pty, "auto").contains("already open"));
        QVERIFY(panel.addBoard("/dev/null", "auto", "no spaces").contains("board id"));
        QVERIFY(panel.addBoard("/dev/null", "auto", {}, 40).contains("baud"));
        QVERIFY(panel.addBoard("/dev/null", "nmea").contains("nmea"));
        QCOMPARE(boards.count(), 2);
        // A port that does not open is added (it is retried, as the main connection is), and
        // says why it has no data.
        QCOMPARE(panel.addBoard("/dev/imuwb-no-such-port", "auto", "ghost"), QString());
        QTRY_VERIFY_WITH_TIMEOUT(!boards.linkProblem(2).isEmpty(), 5000);
        panel.refresh();
        QCOMPARE(panel.table()->item(2, 2)->text(), QString("not connected"));
        QVERIFY(!panel.table()->item(2, 2)->toolTip().isEmpty());
        panel.removeBoard(2);
        QCOMPARE(boards.count(), 2);

        // Each board decodes its own stream; the first names itself, the second keeps its id.
        QTRY_VERIFY_WITH_TIMEOUT(boards.session(0).statistics().samples > 200 &&
                                     boards.session(1).statistics().samples > 50,
                                 10000);
        QTRY_COMPARE_WITH_TIMEOUT(boards.boardId(0), QString("mavlink-uid:00000000c0ffee01"), 5000);
        QVERIFY(boards.idFromStream(0));
        QCOMPARE(boards.boardId(1), QString("bench-board-7"));
        QCOMPARE(boards.session(0).statistics().protocol, std::string("mavlink"));
        QCOMPARE(boards.session(1).statistics().protocol, std::string("vectornav"));
        // The second board's stream says who it is too; the id the user gave stands.
        QTRY_COMPARE_WITH_TIMEOUT(boards.session(1).statistics().device_identity,
                                  std::string("vectornav:1234"), 5000);
        panel.refresh();
        QCOMPARE(panel.table()->item(0, 0)->text(), QString("mavlink-uid:00000000c0ffee01"));
        QCOMPARE(panel.table()->item(1, 0)->text(), QString("bench-board-7"));
        QVERIFY(panel.table()->item(0, 3)->text().toDouble() > 100.0);  // 4x speed
        QCOMPARE(panel.table()->item(0, 4)->text(), QString("0"));

        // Each board records on its own.
        QCOMPARE(panel.toggleRecording(0), QString());
        QTRY_VERIFY_WITH_TIMEOUT(boards.session(0).recordedSamples() > 100, 5000);
        QCOMPARE(panel.toggleRecording(0), QString());
        QVERIFY(!boards.session(0).recording());
        QCOMPARE(QDir(folder.path()).entryList({"mavlink-uid-00000000c0ffee01-*.csv"}).size(), 1);

        // A wizard of its own on each board, bound to that board's session.
        CalibrationWizard* wizard = panel.calibrate(0);
        QVERIFY(wizard);
        QCOMPARE(wizard->boardId(), QString("mavlink-uid:00000000c0ffee01"));
        QVERIFY(wizard->windowTitle().contains("mavlink-uid:00000000c0ffee01"));
        QCOMPARE(panel.calibrate(0), wizard);  // once per board
        CalibrationWizard* second = panel.calibrate(1);
        QVERIFY(second && second != wizard);
        QCOMPARE(second->boardId(), QString("bench-board-7"));
        // A 4x tumble: the magnetometer step fills within seconds.
        QTRY_VERIFY_WITH_TIMEOUT(wizard->magnetometer().samples().size() > 1500, 20000);
        QVERIFY(wizard->computeResults());
        QTemporaryDir registry_dir;
        const QString registry = "sqlite:" + registry_dir.filePath("boards.sqlite");
        QVERIFY(wizard->saveToRegistry("bad id", registry).contains("board id"));
        QCOMPARE(wizard->saveToRegistry({}, registry), QString());
        registry::BoardRegistry check(registry::RegistryLocation::parse(registry.toStdString()));
        const auto history = check.history("mavlink-uid:00000000c0ffee01");
        QCOMPARE(history.size(), std::size_t{1});
        QVERIFY(history[0].profile_json.find("mavlink-uid:00000000c0ffee01") != std::string::npos);
        QVERIFY(check.history("bench-board-7").empty());

        const QString shot = QString(IMUWB_SCREENSHOT_DIR) + "/bench-panel.png";
        QVERIFY(panel.grab().save(shot));

        // Removing a board closes its port and its wizard; the other goes on.
        const std::uint64_t before = boards.session(0).statistics().samples;
        panel.removeBoard(1);
        QCOMPARE(boards.count(), 1);
        QCOMPARE(panel.table()->rowCount(), 1);
        QTRY_VERIFY_WITH_TIMEOUT(boards.session(0).statistics().samples > before + 50, 5000);

        // A bench board made the main board's reference: its port is freed and handed on.
        QSignalSpy asked(&panel, &BenchPanel::referenceRequested);
        QVERIFY(!panel.useAsReference(3));
        QVERIFY(panel.useAsReference(0));
        QCOMPARE(asked.size(), 1);
        QCOMPARE(asked[0][0].toString(), mavlink_pty);
        QCOMPARE(asked[0][1].toString(), QString("auto"));
        QCOMPARE(boards.count(), 0);
        device::LiveSession reopened;  // the port is free again
        device::SerialSettings link;
        link.port = mavlink_pty;
        reopened.open(link, "auto");
        QTRY_VERIFY_WITH_TIMEOUT(reopened.statistics().samples > 50, 5000);
    }
};

QTEST_MAIN(TestBenchPanel)
#include "test_bench_panel.moc"
