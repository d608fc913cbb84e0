// SPDX-License-Identifier: GPL-3.0-or-later
// Tools > Boards (boards_window.h): a registry with one board and two profiles shows the board,
// its two profiles, the second with its hard-iron drift from the first; a profile added from a
// file lands under the id given; a bad id is refused with the reason and adds nothing; the
// window is in the Tools menu.
#include <QApplication>
#include <QMenuBar>
#include <QTableWidget>
#include <QTemporaryDir>
#include <QtTest>

#include <nlohmann/json.hpp>

#include "imuwb/device/live_session.h"
#include "imuwb/device/replay_session.h"
#include "imuwb/io/calibration_json.h"
#include "imuwb/registry/board_registry.h"
#include "imuwb/views/boards_window.h"
#include "imuwb/views/main_window.h"
#include "imuwb/views/vtk_view.h"
#include "registry_profile.h"

using namespace imuwb;

namespace {
std::string profileJson(double hard_iron_x_uT) {
    return test::registryProfileJson("SN-7", hard_iron_x_uT);
}
}  // namespace

class TestBoardsWindow : public QObject {
    Q_OBJECT
  private slots:
    void showsTheBoardsTheirProfilesAndTheDrift() {
        QTemporaryDir dir;
        const QString db = dir.filePath("boards.sqlite");
        {
            registry::BoardRegistry reg(registry::RegistryLocation::parse(db.toStdString()));
            reg.add("SN-7", profileJson(10.0), "bench-a");
            reg.add("SN-7", profileJson(13.0), "bench-a");
        }
        views::BoardsWindow w(db);
        QVERIFY2(w.error().isEmpty(), qPrintable(w.error()));
        QCOMPARE(w.boardsTable()->rowCount(), 1);
        QCOMPARE(w.boardsTable()->item(0, 0)->text(), QString("SN-7"));
        QCOMPARE(w.boardsTable()->item(0, 3)->text(), QString("pass"));
        w.boardsTable()->selectRow(0);
        QCOMPARE(w.historyTable()->rowCount(), 2);
        QCOMPARE(w.historyTable()->item(0, 4)->text(), QString("first profile"));
        QVERIFY(w.historyTable()->item(1, 4)->text().toDouble() > 1.0);

        const QString file = dir.filePath("p.json");
        QFile f(file);
        QVERIFY(f.open(QIODevice::WriteOnly));
        f.write(QByteArray::fromStdString(profileJson(10.5)));
        f.close();
        QVERIFY(w.addProfile(file, "SN-8").isEmpty());
        QCOMPARE(w.boardsTable()->rowCount(), 2);
        w.boardsTable()->selectRow(0);
        w.show();
        QDir().mkpath(IMUWB_SCREENSHOT_DIR);
        QVERIFY(w.grab().save(QString(IMUWB_SCREENSHOT_DIR) + "/boards_window.png"));
        const QString why = w.addProfile(file, "no spaces");
        QVERIFY2(why.contains("board id"), qPrintable(why));
        QCOMPARE(w.boardsTable()->rowCount(), 2);
    }

    void theToolsMenuOpensIt() {
        device::LiveSession live;
        device::ReplaySession replay;
        views::MainWindow window(live, replay);
        QStringList actions;
        for (QAction* menu : window.menuBar()->actions())
            if (menu->menu())
                for (QAction* a : menu->menu()->actions()) actions << a->text();
        QVERIFY2(actions.contains("&Boards..."), qPrintable(actions.join(", ")));
    }
};

int main(int argc, char** argv) {
    if (qEnvironmentVariableIsEmpty("DISPLAY") && qEnvironmentVariableIsEmpty("QT_QPA_PLATFORM"))
        qputenv("QT_QPA_PLATFORM", "offscreen");
    // The window's settings (docks, the registry's place) go to a folder of the test's own.
    QTemporaryDir config;
    qputenv("XDG_CONFIG_HOME", config.path().toUtf8());
    views::VtkView::configureDefaultSurfaceFormat();
    QApplication app(argc, argv);
    qRegisterMetaType<device::LiveBatch>();
    TestBoardsWindow test;
    return QTest::qExec(&test, argc, argv);
}
#include "test_boards_window.moc"
