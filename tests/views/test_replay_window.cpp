// SPDX-License-Identifier: GPL-3.0-or-later
// A reviewer's replay in the main window: a BROAD trial opened from the replay bar shows the
// EKF and the optical reference in the attitude plots, a second filter runs beside the first,
// and a parameter edited in the filter panel re-runs the trial. A screenshot goes to the build
// folder.
#include <QApplication>
#include <QDockWidget>
#include <QDoubleSpinBox>
#include <QLabel>
#include <QLineEdit>
#include <QMenuBar>
#include <QProcess>
#include <QPushButton>
#include <QSpinBox>
#include <QTabWidget>
#include <QTableWidget>
#include <QTemporaryDir>
#include <QtTest>
#include <algorithm>
#include <cmath>
#include <numbers>

#include "imuwb/device/live_session.h"
#include "imuwb/device/replay_session.h"
#include "imuwb/frames.h"
#include "imuwb/io/calibration_json.h"
#include "imuwb/views/attitude_plots.h"
#include "imuwb/views/filter_panel.h"
#include "imuwb/views/main_window.h"
#include "imuwb/views/plot_style.h"
#include "imuwb/views/replay_bar.h"
#include "imuwb/views/sensor_plots.h"
#include "imuwb/views/vtk_view.h"
#include "qcustomplot.h"

using namespace imuwb;

namespace {
// The simulated board on a pty (IMUWB_CLI board ARGS); its pty's path, empty if it did not start.
QString startBoard(QProcess& board, const QStringList& args) {
    board.start(IMUWB_CLI, QStringList{"board"} + args);
    if (!board.waitForReadyRead(10000)) return {};
    return QString::fromUtf8(board.readLine()).trimmed();
}

bool settled(const device::ReplaySession& r) {
    return QTest::qWaitFor([&] { return !r.busy(); }, 20000);
}

// A main window on a data path of its own, shown at the size given.
struct ShownWindow {
    device::LiveSession live;
    device::ReplaySession replay;
    views::MainWindow window{live, replay};
    ShownWindow(int width, int height) {
        window.resize(width, height);
        window.show();
    }
    bool exposed() { return QTest::qWaitForWindowExposed(&window); }
};
}  // namespace

class TestReplayWindow : public QObject {
    Q_OBJECT
  private slots:
    void initTestCase() {
        if (qEnvironmentVariableIsEmpty("DISPLAY")) QSKIP("needs an X server: run under xvfb-run");
        QStandardPaths::setTestModeEnabled(true);  // QSettings of a test, not the user's
    }

    // The filter panel is where a user tunes: at 1500 x 950 its parameter table showed two rows
    // (stacked under the connection and the reference). A tab beside Reference device and
    // Bench, in front, it shows eight.
    void theParameterTableShowsSeveralRows() {
        ShownWindow shown(1500, 950);
        QVERIFY(shown.exposed());
        views::MainWindow& window = shown.window;
        QTest::qWait(100);
        auto* table = window.filterPanel()->findChild<QTableWidget*>();
        QVERIFY(table);
        QVERIFY(table->isVisible());
        QVERIFY(table->rowCount() > 10);
        const int row_height = table->rowHeight(0);
        QVERIFY(row_height > 0);
        const int rows_shown = table->viewport()->height() / row_height;
        QVERIFY2(rows_shown >= 6, qPrintable(QString("%1 rows shown").arg(rows_shown)));
    }

    void broadTrialShowsTheEstimateAgainstItsReference() {
        ShownWindow shown(1280, 900);
        QVERIFY(shown.exposed());
        views::MainWindow& window = shown.window;
        device::ReplaySession& replay = shown.replay;
        window.filterPanel()->setFilter(0, "robust");
        window.filterPanel()->setFilter(1, "");
        QString error;
        const QString trial =
            QString(IMUWB_SHARED_DIR) + "/datasets/broad/06_undisturbed_fast_rotation_A.mat";
        QVERIFY2(window.replayBar()->open(trial, &error), qPrintable(error));
        replay.seek(replay.startSeconds() + 45.0);
        QVERIFY(settled(replay));  // the filters run to the playhead on a worker thread
        QTest::qWait(200);
        views::AttitudePlots* plots = window.plots();
        QVERIFY(plots->estimatePoints() > 1000);  // 20 s window and more at 250 points/s
        QVERIFY(plots->referencePoints() > 1000);
        const auto rmse = plots->windowRmseDeg(0);
        QVERIFY(rmse.has_value());
        QVERIFY2(*rmse < 10.0, qPrintable(QString::number(*rmse)));

        // The paper's experiment 2 on this trial: a second filter beside the first.
        window.filterPanel()->setFilter(1, "gyro");
        QVERIFY(settled(replay));
        QTest::qWait(200);
        QVERIFY(plots->windowRmseDeg(1).has_value());
        QVERIFY(*plots->windowRmseDeg(1) != *plots->windowRmseDeg(0));

        // An edit re-runs the trial to the playhead with the new value.
        QVERIFY(window.filterPanel()->setParameter(0, "acc_noise", 5.0));
        QCOMPARE(window.filterPanel()->parameter(0, "acc_noise"), 5.0);
        QCOMPARE(replay.filters().config(0)->acc_noise_mps2, 5.0);
        QCOMPARE(shown.live.filters().config(0)->acc_noise_mps2, 5.0);
        QVERIFY(!window.filterPanel()->setParameter(0, "no_such_parameter", 1.0));
        // Outside its stated range a value is refused and the filter keeps the last one (a
        // negative noise density once sent the error to 175 deg).
        QVERIFY(!window.filterPanel()->setParameter(0, "gyro_noise_density", -5.0));
        QVERIFY(replay.filters().config(0)->gyro_noise_density_radps_sqrthz > 0.0);
        QVERIFY(!window.filterPanel()->setParameter(0, "mag_heading_only", 0.5));
        QVERIFY(!window.filterPanel()->setParameter(1, "acc_noise", 1.0));  // gyro: no EKF
        // The table shows words (issue 15, point 7); typing a value in it still applies by the
        // parameter's name.
        QTableWidget* table = window.filterPanel()->findChild<QTableWidget*>();
        QVERIFY(table && table->rowCount() > 5);
        int acc_row = -1;
        for (int r = 0; r < table->rowCount(); ++r) {
            QVERIFY2(!table->item(r, 0)->text().contains('_'),
                     qPrintable(table->item(r, 0)->text()));
            if (table->item(r, 0)->text() == "acc noise") acc_row = r;
        }
        QVERIFY(acc_row >= 0);
        // Units as a reader writes them (point 7: "uT", "m/s^2" in the GUI).
        QCOMPARE(table->item(acc_row, 2)->text(), QString("m/s²"));
        for (int r = 0; r < table->rowCount(); ++r)
            for (const char* ascii : {"^2", "uT", "sqrt("})
                QVERIFY2(!table->item(r, 2)->text().contains(ascii),
                         qPrintable(table->item(r, 2)->text()));
        table->item(acc_row, 1)->setText("4.5");
        QCOMPARE(window.filterPanel()->parameter(0, "acc_noise"), 4.5);
        QVERIFY(settled(replay));
        QTest::qWait(300);
        QVERIFY(plots->estimatePoints() > 1000);
        QVERIFY(plots->windowRmseDeg(0).has_value());

        QDir().mkpath(IMUWB_SCREENSHOT_DIR);
        const QImage shot = window.grab().toImage();
        QVERIFY(shot.save(QString(IMUWB_SCREENSHOT_DIR) + "/replay_broad.png"));
        std::vector<QRgb> colours;
        for (int y = 0; y < shot.height(); y += 4)
            for (int x = 0; x < shot.width(); x += 4) colours.push_back(shot.pixel(x, y));
        std::sort(colours.begin(), colours.end());
        QVERIFY(std::unique(colours.begin(), colours.end()) - colours.begin() > 50);
        window.filterPanel()->setFilter(1, "");
    }

    // The filter panel says what the filters have learned of the board: before, only the CLI's
    // `evaluate` printed the magnetometer's delay and the gyro's scale.
    void theFilterPanelSaysWhatTheFiltersLearned() {
        ShownWindow shown(1500, 950);
        QVERIFY(shown.exposed());
        views::MainWindow& window = shown.window;
        device::ReplaySession& replay = shown.replay;
        views::FilterPanel* panel = window.filterPanel();
        panel->setFilter(0, "robust");
        panel->setFilter(1, "gyro");
        QVERIFY(panel->learnedText().isEmpty());
        QString error;
        const QString trial =
            QString(IMUWB_SHARED_DIR) + "/datasets/broad/21_undisturbed_fast_combined.mat";
        QVERIFY2(window.replayBar()->open(trial, &error), qPrintable(error));
        replay.seek(replay.startSeconds() + 60.0);
        QVERIFY(settled(replay));
        QTest::qWait(200);
        const QString text = panel->learnedText();
        for (const char* words : {"<b>robust</b>: gyro bias", "°/s", "behind the gyro",
                                  "gyro scale", "<b>gyro</b>: integrates the gyro"})
            QVERIFY2(text.contains(words), qPrintable(words + QString(" not in: ") + text));
        auto* label = panel->findChild<QLabel*>("learnedState");
        QVERIFY(label && label->isVisible());
        // The numbers are the filter's: the delay as the replay's filter has it.
        const auto learned = replay.filters().learned(0);
        QVERIFY(learned && learned->mag_delay_s);
        const QString delay =
            QString::asprintf("magnetometer %.1f ms", *learned->mag_delay_s * 1e3);
        QVERIFY2(text.contains(delay), qPrintable(delay + " not in: " + text));
        // Seen in a screenshot: a delay of -0.04 ms read "magnetometer -0.0 ms behind the gyro".
        {
            device::LearnedState tiny;
            tiny.mag_delay_s = -4e-5;
            panel->showLearned({tiny, std::nullopt});
            QVERIFY2(panel->learnedText().contains("magnetometer 0.0 ms behind") &&
                         !panel->learnedText().contains("-0.0"),
                     qPrintable(panel->learnedText()));
        }
        // Without the comparison, once the trial has run again, the panel speaks of robust alone.
        panel->setFilter(1, "");
        QVERIFY(settled(replay));
        QTRY_VERIFY(panel->learnedText().contains("<b>robust</b>"));
        QVERIFY2(!panel->learnedText().contains("gyro</b>"), qPrintable(panel->learnedText()));
    }

    // Fixed: a roll near 180 deg, wrapping between +180 and -180, was drawn as a row of
    // vertical lines across the plot (adaptive sampling joined each pixel column's extremes
    // across the NaN that breaks the wrap).
    void aRollNearAHalfTurnDrawsNoLinesAcrossThePlot() {
        views::AttitudePlots plots;
        plots.resize(900, 500);
        plots.show();
        QVERIFY(QTest::qWaitForWindowExposed(&plots));
        constexpr double kDeg = std::numbers::pi / 180.0;
        for (double t = 0.0; t < 20.0; t += 0.004) {
            EulerZyx e;
            e.roll_rad = (180.0 + 5.0 * std::sin(2.0 * std::numbers::pi * 0.5 * t)) * kDeg;
            e.pitch_rad = 60.0 * kDeg;
            e.yaw_rad = 90.0 * kDeg;
            plots.append(t, quatFromEuler(e), std::nullopt);
        }
        QTest::qWait(300);  // redrawn at 20 Hz
        QCustomPlot* angles = plots.findChildren<QCustomPlot*>().front();
        const QImage img = angles->toPixmap().toImage();
        const QColor roll = views::axisColour(0);
        // The left half of the plot (the legend is on the right), between -150 and 150 deg:
        // the roll stays within 5 deg of +-180, so none of its colour may be there.
        const QRect area = angles->axisRect()->rect();
        const int top = static_cast<int>(angles->yAxis->coordToPixel(150.0));
        const int bottom = static_cast<int>(angles->yAxis->coordToPixel(-150.0));
        int roll_pixels = 0;
        for (int y = top; y <= bottom; ++y)
            for (int x = area.left(); x < area.center().x(); ++x) {
                const QColor c = img.pixelColor(x, y);
                roll_pixels += std::abs(c.red() - roll.red()) < 40 &&
                               std::abs(c.green() - roll.green()) < 40 &&
                               std::abs(c.blue() - roll.blue()) < 40;
            }
        QCOMPARE(roll_pixels, 0);
        // And the roll is drawn: near the top and bottom edges.
        int near_edges = 0;
        for (int x = area.left(); x < area.center().x(); ++x)
            for (int y = area.top(); y < top; ++y) {
                const QColor c = img.pixelColor(x, y);
                near_edges += std::abs(c.red() - roll.red()) < 40 &&
                              std::abs(c.green() - roll.green()) < 40 &&
                              std::abs(c.blue() - roll.blue()) < 40;
            }
        QVERIFY(near_edges > 100);
    }

    void profileNoiseModelBecomesTheEkfsProcessNoise() {
        device::LiveSession live;
        device::ReplaySession replay;
        views::MainWindow window(live, replay);
        window.filterPanel()->setFilter(0, "paper");
        QVERIFY(!window.filterPanel()->useProfileGyroNoise(0));  // no profile applied yet
        calib::CalibrationProfile profile;
        calib::GyroNoiseCalibration noise;
        noise.white_noise_radps_sqrthz = Vec3::Constant(0.004);
        noise.gm_beta_per_s = Vec3(0.005, 0.004, 0.003);
        noise.gm_sigma_radps = Vec3::Constant(0.002);
        profile.gyroscope_noise = noise;
        QTemporaryDir dir;
        const QString path = dir.filePath("noise.json");
        io::writeCalibrationProfile(profile, path.toStdString());
        QVERIFY(window.loadCalibration(path));
        QVERIFY(replay.filters().calibrated() && live.filters().calibrated());
        QVERIFY(window.filterPanel()->useProfileGyroNoise(0));
        QCOMPARE(window.filterPanel()->parameter(0, "bias_beta_z"), 0.003);
        QCOMPARE(live.filters().config(0)->gyro_noise_density_radps_sqrthz, 0.004);
        QCOMPARE(replay.filters().config(0)->bias_sigma_radps.x(), 0.002);
        window.filterPanel()->setFilter(0, "robust");
    }

    void connectingToABoardEndsTheReplay() {
        device::LiveSession live;
        device::ReplaySession replay;
        views::MainWindow window(live, replay);
        QVERIFY(window.replayBar()->open(QString(IMUWB_SHARED_DIR) +
                                         "/datasets/broad/01_undisturbed_slow_rotation_A.mat"));
        QVERIFY(replay.isOpen());
        window.connectTo("/nonexistent/ttyUSB9", "native");  // retried until it appears
        QVERIFY(live.isOpen());
        QVERIFY(!replay.isOpen());
        auto* play = window.replayBar()->findChild<QPushButton*>();
        QVERIFY(play);
        bool any_enabled = false;
        for (auto* b : window.replayBar()->findChildren<QPushButton*>())
            if (b->text() == "Play" || b->text() == "Pause") any_enabled = b->isEnabled();
        QVERIFY(!any_enabled);
        live.close();
    }

    // Looked at in a screenshot (MotionCal board on a pty, 1300 x 850): the Source row's
    // two-line text ("PJRC/NXP's Raw: scale (8192 counts per 9.80665 m/s^2), recognised from
    // the stream") was cut through its second line. The row is as tall as its text.
    void theSourceRowShowsItsWholeText() {
        QProcess board;
        const QString pty =
            startBoard(board, {"--protocol", "motioncal", "--rate", "100", "--wait-for-reader"});
        QVERIFY(!pty.isEmpty());
        device::LiveSession live;
        device::ReplaySession replay;
        views::MainWindow window(live, replay);
        window.setUnattended(true);
        window.resize(1300, 850);
        window.show();
        QVERIFY(QTest::qWaitForWindowExposed(&window));
        window.connectTo(pty, "motioncal");
        QLabel* source = nullptr;
        QTRY_VERIFY_WITH_TIMEOUT(
            [&] {
                for (QLabel* l : window.findChildren<QLabel*>())
                    if (l->text().contains("recognised from the stream")) source = l;
                return source != nullptr;
            }(),
            10000);
        QTest::qWait(200);  // the layout follows the text on the next pass
        QVERIFY2(source->height() >= source->heightForWidth(source->width()),
                 qPrintable(QString("%1 px tall, its text needs %2 at %3 px wide")
                                .arg(source->height())
                                .arg(source->heightForWidth(source->width()))
                                .arg(source->width())));
        live.close();
    }

    // Issue 14: the MAVLink vehicle and signing key are choices in the connection panel. A key
    // that is not 64 hex digits is refused before connecting (unattended: on stderr); with the
    // board's key the Source row says the signatures verified.
    void mavlinkChoicesInTheConnectionPanel() {
        const QString key = "0123456789abcdef0123456789abcdef0123456789abcdef0123456789abcdef";
        QProcess board;
        const QString pty = startBoard(board, {"--protocol", "mavlink", "--rate", "100",
                                               "--mavlink-key", key, "--wait-for-reader"});
        QVERIFY(!pty.isEmpty());
        device::LiveSession live;
        device::ReplaySession replay;
        views::MainWindow window(live, replay);
        window.setUnattended(true);
        window.show();
        QLineEdit* key_edit = nullptr;
        for (QLineEdit* e : window.findChildren<QLineEdit*>())
            if (e->placeholderText().contains("signing key")) key_edit = e;
        QVERIFY(key_edit);
        QSpinBox* system = nullptr;
        for (QSpinBox* b : window.findChildren<QSpinBox*>())
            if (b->specialValueText() == "first with IMU data") system = b;
        QVERIFY(system);
        QCOMPARE(system->maximum(), 255);
        key_edit->setText("12ab");
        window.connectTo(pty, "mavlink");
        QVERIFY(!live.isOpen());  // refused, saying why (stderr)
        key_edit->setText(key);
        system->setValue(1);
        window.connectTo(pty, "mavlink");
        QVERIFY(live.isOpen());
        QTRY_VERIFY_WITH_TIMEOUT(live.statistics().samples > 100, 10000);
        QTRY_VERIFY_WITH_TIMEOUT(
            [&] {
                for (QLabel* l : window.findChildren<QLabel*>())
                    if (l->text().contains("signatures verified") && l->text().contains("system 1"))
                        return true;
                return false;
            }(),
            5000);
        QCOMPARE(live.statistics().signatures_refused, std::uint64_t{0});
        live.close();
        board.kill();
        board.waitForFinished();
    }

    // Issue 15, point 2: a connect to a missing port left "Disconnect" on the button and no
    // dialog. Now the panel says not connected, why, and what to try (stderr when unattended).
    void aFailedConnectLeavesThePanelNotConnected() {
        device::LiveSession live;
        device::ReplaySession replay;
        views::MainWindow window(live, replay);
        window.setUnattended(true);
        window.show();
        window.connectTo("/dev/ttyUSB9-imuwb-missing", "native");
        QTRY_VERIFY_WITH_TIMEOUT(!live.isOpen(), 5000);
        QPushButton* connect = nullptr;
        for (QPushButton* b : window.findChildren<QPushButton*>())
            if (b->text() == "Connect" || b->text() == "Disconnect") connect = b;
        QVERIFY(connect);
        QCOMPARE(connect->text(), QString("Connect"));
        bool said = false;
        for (QLabel* l : window.findChildren<QLabel*>())
            said = said || (l->text().startsWith("not connected") &&
                            l->text().contains("no such device") && l->text().contains("ports"));
        QVERIFY(said);
    }

    // Issue 15, point 4: Record failed without ~/Documents and could not be told where to
    // write; the saved path widened the dock from 280 to 520 px.
    void recordsIntoAChosenFolderThatIsCreated() {
        QTemporaryDir dir;
        const QString folder = dir.filePath("bench/recordings");  // does not exist yet
        QProcess board;
        const QString pty = startBoard(board, {"--protocol", "native", "--rate", "200"});
        QVERIFY(!pty.isEmpty());
        device::LiveSession live;
        device::ReplaySession replay;
        views::MainWindow window(live, replay);
        window.setUnattended(true);
        window.resize(1200, 800);
        window.show();
        QVERIFY(QTest::qWaitForWindowExposed(&window));
        window.setRecordingFolder(folder);
        QCOMPARE(window.recordingFolder(), folder);
        window.connectTo(pty, "native");
        QTRY_VERIFY_WITH_TIMEOUT(live.statistics().samples > 50, 10000);
        QWidget* dock = nullptr;
        for (QDockWidget* d : window.findChildren<QDockWidget*>())
            if (d->objectName() == "connectionDock") dock = d;
        QVERIFY(dock);
        const int width_before = dock->width();
        window.toggleRecording();
        QVERIFY(window.recording());
        QTest::qWait(600);
        window.toggleRecording();
        QVERIFY(!window.recording());
        QTest::qWait(200);
        const QStringList files = QDir(folder).entryList({"imu-workbench-*"}, QDir::Files);
        QCOMPARE(files.size(), 2);  // NAME.raw and NAME.csv
        QVERIFY(QFileInfo(QDir(folder).filePath(files.filter(".csv").value(0))).size() > 0);
        QVERIFY2(dock->width() <= width_before + 4,
                 qPrintable(QString("%1 -> %2 px").arg(width_before).arg(dock->width())));
        live.close();
        board.kill();
        board.waitForFinished();
    }

    // Issue 15, points 1 and 7: a Help menu with the shortcuts and About; Pause says Resume
    // while paused.
    void helpMenuAndPauseSayWhatTheyDo() {
        device::LiveSession live;
        device::ReplaySession replay;
        views::MainWindow window(live, replay);
        QStringList menus;
        for (QAction* a : window.menuBar()->actions()) menus << a->text();
        QVERIFY2(menus.contains("&Help"), qPrintable(menus.join(',')));
        const QString keys = window.shortcutsText();
        for (const char* key : {"Ctrl+K", "Ctrl+R", "Ctrl+O", "Space", "Ctrl+Shift+C"})
            QVERIFY2(keys.contains(key), qPrintable(keys));
        QVERIFY(window.aboutText().contains("GPL-3.0-or-later"));
        QVERIFY(window.aboutText().contains("Ye, Du and Wang"));
        QPushButton* pause = nullptr;
        for (QPushButton* b : window.findChildren<QPushButton*>())
            if (b->text() == "Pause") pause = b;
        QVERIFY(pause);
        pause->click();
        QCOMPARE(pause->text(), QString("Resume"));
        pause->click();
        QCOMPARE(pause->text(), QString("Pause"));
    }

    // Issue 15, point 1, as measured at 1200 x 800: legends covered the newest data, the
    // stacked plots' time axes did not line up, the angle axis was fixed at +-180 so a level
    // flight was a flat line, and a file starting at 0 showed 15 s of empty negative time.
    void attitudePlotsShowTheDataNotTheFrame() {
        views::AttitudePlots plots;
        plots.resize(900, 420);
        plots.show();
        QVERIFY(QTest::qWaitForWindowExposed(&plots));
        for (int k = 0; k <= 500; ++k) {  // 5 s of a level flight: roll and pitch within 3 deg
            const double t = 0.01 * k;
            const Quat q = quatFromEuler({0.05 * std::sin(t), 0.03, 0.2});
            plots.append(t, q, q);
        }
        QTest::qWait(200);  // the 20 Hz redraw
        const QCustomPlot* angles = plots.anglePlot();
        const QCustomPlot* error = plots.errorPlot();
        QVERIFY2(angles->xAxis->range().lower >= -1e-9,
                 qPrintable(QString::number(angles->xAxis->range().lower)));
        QCOMPARE(angles->xAxis->range().upper, plots.windowSeconds());
        const QCPRange y = angles->yAxis->range();
        // The data span -2.9 (roll) to 11.5 deg (yaw): all of it shown, and not +-180.
        QVERIFY2(y.size() < 40.0 && y.lower <= -2.86 && y.upper >= 11.46,
                 qPrintable(QString("%1 .. %2").arg(y.lower).arg(y.upper)));
        for (const QCustomPlot* p : {angles, error})
            QVERIFY(!p->legend->outerRect().intersects(p->axisRect()->rect()));
        QCOMPARE(angles->axisRect()->left(), error->axisRect()->left());
        // No overlapping tick labels: each has at least a line and a half of height.
        for (const QCustomPlot* p : {angles, error}) {
            const int line = QFontMetrics(p->yAxis->tickLabelFont()).height();
            QVERIFY2(p->yAxis->tickVector().size() * 1.5 * line <= p->axisRect()->height(),
                     qPrintable(QString("%1 ticks in %2 px")
                                    .arg(p->yAxis->tickVector().size())
                                    .arg(p->axisRect()->height())));
        }
        QCOMPARE(angles->axisRect()->width(), error->axisRect()->width());
        // 5 s of data in the 20 s window: the RMSE is said to cover the 5 s (a 2 s file was said
        // to be scored "over 20 s").
        QVERIFY2(plots.rmseText().contains("over 5.0 s"), qPrintable(plots.rmseText()));
        // Export of what is shown: a PNG that reads back, and the window's data as CSV.
        QTemporaryDir dir;
        const QString base = dir.filePath("plots");
        QCOMPARE(plots.exportWindow(base), QString());
        QImage picture(base + ".png");
        QCOMPARE(picture.size(), plots.size() * plots.devicePixelRatio());
        QFile csv(base + ".csv");
        QVERIFY(csv.open(QIODevice::ReadOnly));
        const QStringList lines = QString::fromUtf8(csv.readAll()).split('\n', Qt::SkipEmptyParts);
        QCOMPARE(lines.front(), QString("plot,graph,t_s,value"));
        QVERIFY(lines.size() > 6 * 250);  // 6 traces, 5 s at 250 points/s (thinned), and errors
        QVERIFY2(lines.filter("\"roll estimate\"").size() > 200, qPrintable(lines.value(1)));
        // The same as SVG vectors: an <svg> document of the plots' size with the traces as
        // paths (point 1: "export ... as PNG/SVG").
        QFile svg(base + ".svg");
        QVERIFY(svg.open(QIODevice::ReadOnly));
        const QString vector = QString::fromUtf8(svg.readAll());
        QVERIFY2(vector.contains("<svg") && vector.contains("</svg>"),
                 qPrintable(vector.left(200)));
        QVERIFY2(vector.count("<path") + vector.count("<polyline") >= 6,
                 qPrintable(QString::number(vector.count("<path"))));
        QCOMPARE(plots.exportWindow(dir.filePath("no/such/folder/plots")).isEmpty(), false);
        QVERIFY(!QFile::exists(dir.filePath("no/such/folder/plots.svg")));
        plots.setAngleRangeFixed(true);
        plots.append(5.01, Quat::Identity(), Quat::Identity());
        QTest::qWait(200);
        QCOMPARE(angles->yAxis->range().lower, -180.0);
    }

    // Point 2: "history is kept until the user clears it". A new stream (a reconnect, whose
    // session time starts again at 0) goes on after the old data instead of wiping it or
    // drawing over it; Clear empties the plots.
    void historyIsKeptAcrossANewStreamUntilCleared() {
        views::AttitudePlots plots;
        plots.resize(900, 420);
        plots.show();
        for (int k = 0; k <= 500; ++k) plots.append(0.01 * k, Quat::Identity(), Quat::Identity());
        const int first_stream = plots.estimatePoints();
        for (int k = 0; k <= 200; ++k)  // the new connection's time starts at 0 again
            plots.append(0.01 * k, quatFromEuler({0.3, 0, 0}), Quat::Identity());
        QTest::qWait(200);
        QVERIFY2(plots.estimatePoints() > first_stream + 150,
                 qPrintable(QString("%1 -> %2").arg(first_stream).arg(plots.estimatePoints())));
        const QCustomPlot* angles = plots.anglePlot();
        // The new stream's points come after the old ones, with a break between them.
        const auto data = angles->graph(0)->data();
        double last_key = -1.0;
        bool ordered = true, broken = false;
        for (auto it = data->constBegin(); it != data->constEnd(); ++it) {
            ordered = ordered && it->key >= last_key;
            broken = broken || !std::isfinite(it->value);
            last_key = it->key;
        }
        QVERIFY(ordered);
        QVERIFY(broken);
        QVERIFY2(last_key > 7.0, qPrintable(QString::number(last_key)));
        plots.clear();
        QCOMPARE(plots.estimatePoints(), 0);
        plots.append(0.0, Quat::Identity(), Quat::Identity());
        QCOMPARE(angles->graph(0)->data()->constBegin()->key, 0.0);  // from the start again
    }

    void clearPlotsIsAnAction() {
        device::LiveSession live;
        device::ReplaySession replay;
        views::MainWindow window(live, replay);
        window.plots()->append(0.0, Quat::Identity(), Quat::Identity());
        QAction* clear = nullptr;
        for (QAction* a : window.findChildren<QAction*>())
            if (a->text() == "C&lear plots") clear = a;
        QVERIFY(clear);
        QCOMPARE(clear->shortcut(), QKeySequence("Ctrl+L"));
        clear->trigger();
        QCOMPARE(window.plots()->estimatePoints(), 0);
        QVERIFY(window.shortcutsText().contains("Ctrl+L"));
    }

    // Point 1's first target, in the main window at the default 1200 x 800: no two y tick
    // labels of any of the five plots overlap (their rectangles, from the axis's tick
    // positions and the label font), and every plot has a crosshair with its readout.
    void tickLabelsDoNotOverlapAndEveryPlotHasACrosshair() {
        device::LiveSession live;
        device::ReplaySession replay;
        views::MainWindow window(live, replay);
        window.resize(1200, 800);
        window.show();
        QVERIFY(QTest::qWaitForWindowExposed(&window));
        auto* sensors = window.findChildren<views::SensorPlots*>().value(0);
        for (int k = 0; k <= 1000; ++k) {
            const double t = 0.01 * k;
            const Quat q = quatFromEuler({0.6 * std::sin(t), 0.3 * std::cos(t), 2.0 * t});
            window.plots()->append(t, q, q * quatFromEuler({0.01, 0, 0}));
            ImuSample s;
            s.t_s = t;
            s.acc_mps2 = Vec3(std::sin(t), 0.2, -9.81);
            s.gyro_radps = Vec3(0.3 * std::cos(t), -0.1, 2.0);
            s.mag_uT = Vec3(20.0 * std::cos(t), 5.0, 42.0);
            sensors->append(s);
        }
        QList<QCustomPlot*> all;
        for (QCustomPlot* p : window.findChildren<QCustomPlot*>()) all << p;
        QCOMPARE(all.size(), 5);
        for (const char* which : {"attitude", "sensors"}) {
            window.showPlots(which);
            QTest::qWait(400);
            for (QCustomPlot* p : all) {
                if (!p->isVisible()) continue;
                const QFontMetrics font(p->yAxis->tickLabelFont());
                QList<QRect> labels;
                for (const double tick : p->yAxis->tickVector()) {
                    const QString text = QString::number(tick);
                    const int y = static_cast<int>(p->yAxis->coordToPixel(tick));
                    labels << QRect(0, y - font.height() / 2, font.horizontalAdvance(text),
                                    font.height());
                }
                for (int i = 1; i < labels.size(); ++i)
                    QVERIFY2(!labels[i].intersects(labels[i - 1]),
                             qPrintable(p->yAxis->label() + ": labels overlap"));
                QVERIFY2(labels.size() >= 2, qPrintable(p->yAxis->label()));
                // The crosshair follows the mouse and the readout names the time under it.
                const QPoint at = p->axisRect()->center();
                QMouseEvent move(QEvent::MouseMove, QPointF(at), QPointF(p->mapToGlobal(at)),
                                 Qt::NoButton, Qt::NoButton, Qt::NoModifier);
                QApplication::sendEvent(p, &move);
                QCPAbstractItem* cross = nullptr;
                for (int i = 0; i < p->itemCount(); ++i)
                    if (p->item(i)->objectName() == "crosshair") cross = p->item(i);
                QVERIFY2(cross && cross->visible(), qPrintable(p->yAxis->label()));
                auto* line = static_cast<QCPItemStraightLine*>(cross);
                QVERIFY(std::abs(p->xAxis->coordToPixel(line->point1->coords().x()) - at.x()) < 2);
            }
        }
    }

    // Point 1: autoscale per axis with a fixed-range option. A fixed y range stays while the
    // data grows past it; back on autoscale it follows the data again.
    void aFixedYRangeStaysWhileTheDataMoves() {
        views::SensorPlots sensors;
        sensors.resize(900, 500);
        sensors.show();
        QVERIFY(QTest::qWaitForWindowExposed(&sensors));
        QCustomPlot* gyro = sensors.timePlots()[1];
        auto feed = [&](double from_s, double rate_dps) {
            for (int k = 0; k < 100; ++k) {
                ImuSample s;
                s.t_s = from_s + 0.01 * k;
                s.acc_mps2 = Vec3(0, 0, -9.81);
                s.gyro_radps = Vec3::Constant(rate_dps * std::numbers::pi / 180.0);
                s.mag_uT = Vec3(20, 0, 40);
                sensors.append(s);
            }
            QTest::qWait(200);
        };
        feed(0.0, 1.0);
        QVERIFY(views::yRangeFixed(gyro) == false);
        const QCPRange followed = gyro->yAxis->range();
        QVERIFY2(followed.contains(1.0) && followed.upper < 5.0,
                 qPrintable(QString("%1 .. %2").arg(followed.lower).arg(followed.upper)));
        views::setYRangeFixed(gyro, true);
        gyro->yAxis->setRange(-2.0, 2.0);
        feed(1.0, 50.0);
        QCOMPARE(gyro->yAxis->range().lower, -2.0);
        QCOMPARE(gyro->yAxis->range().upper, 2.0);
        views::setYRangeFixed(gyro, false);
        feed(2.0, 50.0);
        QVERIFY(gyro->yAxis->range().contains(50.0));
    }

    // A flight log's magnetometer is slower than its IMU: its session holds a reading on one
    // sample in several and zero between (imu_sample.h). The plot drew the zeros, a comb from 0
    // to the field on a replayed ArduPilot log; it draws the readings only, each one (thinning
    // by the IMU's samples would have dropped most of them).
    void theMagnetometerPlotDrawsReadingsNotTheZerosBetween() {
        views::SensorPlots sensors;
        sensors.resize(900, 500);
        sensors.show();
        QVERIFY(QTest::qWaitForWindowExposed(&sensors));
        for (int k = 0; k < 4000; ++k) {  // 10 s at 400 Hz, MAG at 10 Hz
            ImuSample s;
            s.t_s = k / 400.0;
            s.acc_mps2 = Vec3(0, 0, -9.81);
            if (k % 40 == 0) s.mag_uT = Vec3(20, -5, 40);
            sensors.append(s);
        }
        QCustomPlot* mag = sensors.timePlots()[2];
        for (int i = 0; i < 3; ++i) {
            const auto data = mag->graph(i)->data();
            QCOMPARE(data->size(), 100);
            for (auto it = data->constBegin(); it != data->constEnd(); ++it)
                QVERIFY2(it->value != 0.0,
                         qPrintable(QString("axis %1 at %2 s").arg(i).arg(it->key)));
        }
        QCOMPARE(sensors.timePlots()[0]->graph(0)->data()->size(), 2000);  // every other sample
    }

    // Fixed bug: the sensor plots dropped their old points only when drawn, so in a hidden tab
    // (the Attitude tab in front) a long replay grew all nine graphs without bound.
    void hiddenSensorPlotsKeepOnlyAFewWindows() {
        views::SensorPlots sensors;  // never shown
        QCustomPlot* acc = sensors.timePlots()[0];
        for (int k = 0; k < 60 * 200; ++k) {  // 60 s at 200 Hz, the window 10 s
            ImuSample s;
            s.t_s = k / 200.0;
            s.acc_mps2 = Vec3(0, 0, -9.81);
            s.mag_uT = Vec3(20, 0, 40);
            sensors.append(s);
        }
        QCOMPARE(acc->graph(0)->data()->size(), 60 * 200);  // before a redraw: all of it
        // Three windows are kept.
        QTRY_VERIFY_WITH_TIMEOUT(acc->graph(0)->data()->size() <= 30 * 200 + 1, 5000);
        QVERIFY(acc->graph(0)->data()->size() >= 30 * 200 - 1);
        QVERIFY(sensors.timePlots()[2]->graph(0)->data()->size() <= 30 * 200 + 1);
    }

    // Point 1: the plot and dock layout saved and restored under a name, like PlotJuggler's.
    void aNamedLayoutIsRestored() {
        device::LiveSession live;
        device::ReplaySession replay;
        views::MainWindow window(live, replay);
        window.setUnattended(true);
        window.resize(1200, 800);
        window.show();
        QVERIFY(QTest::qWaitForWindowExposed(&window));
        for (const QString& name : window.layoutNames()) window.deleteLayout(name);
        // Names outside 1..40 plain characters are refused and write nothing.
        for (const QString& bad : {QString(), QString("  "), QString("a/b"), QString(41, 'x')})
            QVERIFY2(!window.saveLayout(bad).isEmpty(), qPrintable(bad));
        QVERIFY(window.layoutNames().isEmpty());
        QVERIFY(window.saveLayout(QString(41, 'x')).contains("at most 40"));

        QDoubleSpinBox* window_s = window.findChild<QDoubleSpinBox*>();
        QVERIFY(window_s && window_s->suffix() == " s");
        QPushButton* angles_180 = nullptr;
        for (QPushButton* b : window.findChildren<QPushButton*>())
            if (b->text() == "±180°") angles_180 = b;
        QVERIFY(angles_180);
        QDockWidget* filters = nullptr;
        for (QDockWidget* d : window.findChildren<QDockWidget*>())
            if (d->objectName() == "filterDock") filters = d;
        QVERIFY(filters);

        window.showPlots("sensors");
        window_s->setValue(45);
        angles_180->setChecked(true);
        filters->hide();
        QCustomPlot* mag = window.findChildren<views::SensorPlots*>().value(0)->timePlots()[2];
        views::setYRangeFixed(mag, true);
        mag->yAxis->setRange(-70.0, 70.0);
        QCOMPARE(window.saveLayout(" bench "), QString());
        QCOMPARE(window.layoutNames(), QStringList{"bench"});

        window.showPlots("attitude");
        window_s->setValue(10);
        angles_180->setChecked(false);
        filters->show();
        views::setYRangeFixed(mag, false);
        QVERIFY(!window.restoreLayout("no such layout"));
        QVERIFY(window.restoreLayout("bench"));
        QCOMPARE(window_s->value(), 45.0);
        QVERIFY(angles_180->isChecked());
        QVERIFY(filters->isHidden());
        QVERIFY(views::yRangeFixed(mag));
        QCOMPARE(mag->yAxis->range().lower, -70.0);
        QTabWidget* tabs = nullptr;
        for (QTabWidget* t : window.findChildren<QTabWidget*>())
            if (t->count() == 2 && t->tabText(0) == "Attitude") tabs = t;
        QVERIFY(tabs);
        QCOMPARE(tabs->currentIndex(), 1);
        window.deleteLayout("bench");
        QVERIFY(window.layoutNames().isEmpty());
    }

    void unreadableFileIsRefusedWithItsName() {
        device::LiveSession live;
        device::ReplaySession replay;
        views::MainWindow window(live, replay);
        QString error;
        QVERIFY(!window.replayBar()->open("/nonexistent/trial.mat", &error));
        QVERIFY2(error.contains("trial.mat") && error.contains("no such file"), qPrintable(error));
        QVERIFY(!replay.isOpen());
        // Issue 15, point 3: a binary renamed .csv gave "random.csv:1:1: unknown column '...'"
        // with mojibake; now it says it is not text and which formats the workbench reads.
        QTemporaryDir dir;
        QFile random(dir.filePath("random.csv"));
        QVERIFY(random.open(QIODevice::WriteOnly));
        for (int i = 0; i < 2000; ++i) random.putChar(static_cast<char>((i * 7919 + 13) % 256));
        random.close();
        QVERIFY(!window.replayBar()->open(random.fileName(), &error));
        QVERIFY2(error.contains("not a session CSV") && error.contains(".ulg") &&
                     error.contains(".mat") && !error.contains("unknown column"),
                 qPrintable(error));
    }
};

int main(int argc, char** argv) {
    if (qEnvironmentVariableIsEmpty("DISPLAY") && qEnvironmentVariableIsEmpty("QT_QPA_PLATFORM"))
        qputenv("QT_QPA_PLATFORM", "offscreen");
    views::VtkView::configureDefaultSurfaceFormat();
    QApplication app(argc, argv);
    qRegisterMetaType<device::LiveBatch>();
    TestReplayWindow test;
    return QTest::qExec(&test, argc, argv);
}
#include "test_replay_window.moc"
