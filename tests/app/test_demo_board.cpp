// SPDX-License-Identifier: GPL-3.0-or-later
// The demo's simulated board and its timeline (demo_board.h): what the board announces is
// read exactly, positions fall in the right part across loops and turns, and a skip moves the
// scenario to the next part while the stream loses nothing (issue 15, point 6: at
// --board-speed 4, lingering on a wizard step meant waiting ~45 s for the loop, and nothing
// said what the simulated board was doing).
#include <QSignalSpy>
#include <QtTest>

#include "imuwb/device/demo_board.h"
#include "imuwb/device/live_session.h"

using imuwb::device::DemoBoard;
using imuwb::device::DemoTimeline;

class TestDemoBoard : public QObject {
    Q_OBJECT
  private slots:
    void timelineLinesAreReadAndBadOnesChangeNothing() {
        DemoTimeline t;
        QVERIFY(!t.at(0.0));
        QVERIFY(t.take("scenario workbench-demo speed 4 loop 100 parts 2"));
        QVERIFY(t.take("part tumble 0 40"));
        QVERIFY(t.take("part six-pose 50 90"));
        QVERIFY(t.take("at 0 0"));
        for (const char* bad : {"/dev/pts/7", "part x 10 5", "part y -1 3", "at 1", "at nan 2",
                                "scenario s speed 0 loop 10 parts 1", "", "part"})
            QVERIFY2(!t.take(bad), bad);
        QCOMPARE(t.parts.size(), std::size_t(2));
        QCOMPARE(t.speed, 4.0);
        auto p = t.at(10.0);
        QVERIFY(p);
        QCOMPARE(p->part, 0);
        QCOMPARE(p->next_part, 1);
        QCOMPARE(p->to_next_s, 40.0);
        p = t.at(45.0);  // the turn between the parts
        QCOMPARE(p->part, -1);
        QCOMPARE(p->next_part, 1);
        p = t.at(95.0);  // after the last part: the first of the next loop
        QCOMPARE(p->part, -1);
        QCOMPARE(p->next_part, 0);
        QCOMPARE(p->to_next_s, 5.0);
        p = t.at(260.0);  // third loop, 60 s in
        QCOMPARE(p->part, 1);
        QCOMPARE(p->scenario_s, 60.0);
        QVERIFY(t.take("at 300 55"));  // a skip: board 300 s is scenario 55 s
        QCOMPARE(t.at(310.0)->scenario_s, 65.0);
    }

    void theBoardAnnouncesItsPartsAndSkipsWithoutLosingSamples() {
        DemoBoard board;
        const QString pty =
            board.start(IMUWB_CLI, {"--protocol", "native", "--scenario", "workbench-demo",
                                    "--rate", "100", "--speed", "4", "--wait-for-reader"});
        QVERIFY2(!pty.isEmpty(), qPrintable(board.error()));
        imuwb::device::LiveSession live;
        imuwb::device::SerialSettings link;
        link.port = pty;
        live.open(link, "native");
        QTRY_VERIFY_WITH_TIMEOUT(board.positionNow().has_value(), 5000);
        const DemoTimeline& t = board.timeline();
        QCOMPARE(QString::fromStdString(t.scenario), QString("workbench-demo"));
        QStringList names;
        for (const auto& p : t.parts) names << QString::fromStdString(p.scenario);
        QCOMPARE(names, (QStringList{"tumble", "six-pose", "static", "hover"}));
        QCOMPARE(t.speed, 4.0);
        QCOMPARE(board.positionNow()->part, 0);
        QTRY_VERIFY_WITH_TIMEOUT(live.statistics().samples > 100, 10000);

        QSignalSpy changed(&board, &DemoBoard::timelineChanged);
        board.skipToNextPart();
        QVERIFY(changed.wait(5000));
        auto now = board.positionNow();
        QCOMPARE(now->part, 1);  // six-pose, from its start
        QVERIFY2(std::abs(now->scenario_s - t.parts[1].begin_s) < 1.0,
                 qPrintable(QString::number(now->scenario_s)));
        board.skipToNextPart();
        QVERIFY(changed.wait(5000));
        QCOMPARE(board.positionNow()->part, 2);  // static
        const auto before = live.statistics().samples;
        QTRY_VERIFY_WITH_TIMEOUT(live.statistics().samples > before + 100, 10000);
        // The board's clock and sequence went on: the skips cost no sample.
        QCOMPARE(live.statistics().samples_lost, std::uint64_t(0));
        live.close();
    }
};

QTEST_GUILESS_MAIN(TestDemoBoard)
#include "test_demo_board.moc"
