// SPDX-License-Identifier: GPL-3.0-or-later
// The calibration wizard end to end, as a technician would use it: the simulated board (an
// uncalibrated sensor, the workbench-demo scenario played 10 times faster) on a real
// pseudo-terminal, the wizard's three steps collecting the live stream, the results saved as a
// profile that must be within the calibration issue's tolerances of the simulator's truth, and
// applied to the live stream. Screenshots of every page go to the build folder.
#include <QApplication>
#include <QLabel>
#include <QProcess>
#include <QPushButton>
#include <QStackedWidget>
#include <QTemporaryDir>
#include <QtTest>
#include <algorithm>

#include "ardupilot_log.h"
#include "imuwb/calib/profile_comparison.h"
#include "imuwb/device/demo_board.h"
#include "imuwb/device/live_session.h"
#include "imuwb/device/replay_session.h"
#include "imuwb/io/calibration_json.h"
#include "imuwb/io/session_csv.h"
#include "imuwb/io/truth_json.h"
#include "imuwb/sim/simulator.h"
#include "imuwb/views/allan_plot.h"
#include "imuwb/views/calibration_wizard.h"
#include "imuwb/views/magnetometer_cloud_view.h"
#include "imuwb/views/pose_guide.h"
#include "imuwb/views/thermal_plot.h"
#include "imuwb/views/vtk_view.h"
#include "imuwb/wizard/counted.h"

using imuwb::views::CalibrationWizard;

namespace {
int distinctColours(const QImage& img) {
    std::vector<QRgb> colours;
    for (int y = 0; y < img.height(); y += 3)
        for (int x = 0; x < img.width(); x += 3) colours.push_back(img.pixel(x, y));
    std::sort(colours.begin(), colours.end());
    return static_cast<int>(std::unique(colours.begin(), colours.end()) - colours.begin());
}

// The simulated board on a pty with the live session connected to it; stopped when it goes.
struct SimulatedBoard {
    QProcess process;
    imuwb::device::LiveSession session;
    bool start(const QString& protocol, const QStringList& options) {
        process.start(IMUWB_CLI,
                      QStringList{"board", "--protocol", protocol, "--wait-for-reader"} + options);
        if (!process.waitForReadyRead(10000)) return false;
        imuwb::device::SerialSettings link;
        link.port = QString::fromUtf8(process.readLine()).trimmed();
        session.open(link, protocol.toStdString());
        return true;
    }
    ~SimulatedBoard() {
        session.close();
        process.terminate();
        process.waitForFinished(3000);
    }
};

// The "Restart this step" button on the wizard's page `page`.
QPushButton* restartButtonOf(QWidget& wizard, int page) {
    auto* pages = wizard.findChild<QStackedWidget*>();
    if (!pages) return nullptr;
    for (QPushButton* b : pages->widget(page)->findChildren<QPushButton*>())
        if (b->text() == "Restart this step") return b;
    return nullptr;
}

// A wizard fed by the replay of a simulated session (written as a recording first), played at
// `speed`.
struct ReplayedWizard {
    ReplayedWizard(const imuwb::sim::SimulatedSession& sim, double speed) {
        const QString recording = dir.filePath("recording.csv");
        imuwb::io::writeSessionCsv(sim.session, recording.toStdString());
        replay.open(recording);
        wizard = std::make_unique<CalibrationWizard>(live, &replay);
        wizard->show();
        replay.setSpeed(speed);
        replay.play();
    }
    QTemporaryDir dir;
    imuwb::device::LiveSession live;
    imuwb::device::ReplaySession replay;
    std::unique_ptr<CalibrationWizard> wizard;
};

void screenshot(QWidget* w, const QString& name) {
    QDir().mkpath(IMUWB_SCREENSHOT_DIR);
    QVERIFY(w->grab().save(QString(IMUWB_SCREENSHOT_DIR) + "/" + name));
}
}  // namespace

class TestCalibrationWizard : public QObject {
    Q_OBJECT
  private slots:
    void initTestCase() {
        if (qEnvironmentVariableIsEmpty("DISPLAY")) QSKIP("needs an X server: run under xvfb-run");
    }

    void wizardCalibratesTheSimulatedBoardWithinTolerances() {
        SimulatedBoard board;
        QVERIFY(board.start("native", {"--scenario", "workbench-demo", "--sensor", "raw", "--rate",
                                       "200", "--speed", "10"}));
        imuwb::device::LiveSession& session = board.session;
        CalibrationWizard wizard(session);
        wizard.show();
        QVERIFY(QTest::qWaitForWindowExposed(&wizard));

        // 1: the tumble (120 s of board time, 12 s here).
        QTRY_VERIFY_WITH_TIMEOUT(wizard.magnetometer().done(), 60000);
        QTest::qWait(400);  // the page's refresh and the cloud's redraw
        auto* cloud = wizard.findChild<imuwb::views::MagnetometerCloudView*>();
        QVERIFY(cloud && cloud->pointsShown() > 300);
        QVERIFY(distinctColours(cloud->grabFramebuffer()) > 20);
        screenshot(&wizard, "wizard_1_magnetometer.png");

        // 2: the still poses; the step restarted while the board still tumbles (the board plays
        // its poses once, so a restart after one would lose it: tests/wizard restarts part-way
        // through the poses), and Next pressed late: the board already lies still for the gyro.
        wizard.setStep(CalibrationWizard::kAccelerometer);
        QTest::qWait(300);
        QVERIFY(!wizard.accelerometer().samples().empty());
        QPushButton* restart_poses = restartButtonOf(wizard, 1);
        QVERIFY(restart_poses && restart_poses->isEnabled());
        restart_poses->click();
        QCOMPARE(wizard.accelerometer().poses().size(), std::size_t{0});
        QTRY_VERIFY_WITH_TIMEOUT(wizard.accelerometer().done(), 60000);
        QTest::qWait(400);
        screenshot(&wizard, "wizard_2_accelerometer.png");
        QTest::qWait(1500);  // late Next: 15 s of board time
        const auto shown = wizard.accelerometer().fit()->calibration;

        // 3: a 40 s still recording, started while the board still turns into the still part.
        wizard.setStep(CalibrationWizard::kGyroscope);
        wizard.startGyroRecording(40.0);
        QTRY_VERIFY_WITH_TIMEOUT(!wizard.gyroFitRunning() && wizard.gyroscope().done(), 60000);
        QTest::qWait(400);
        auto* allan = wizard.findChild<imuwb::views::AllanPlot*>();
        QVERIFY(allan && allan->pointCount() >= 24);
        screenshot(&wizard, "wizard_3_gyro.png");

        // 4: results, saved, compared with the truth, applied.
        QSignalSpy ready(&wizard, &CalibrationWizard::resultsReady);
        wizard.setStep(CalibrationWizard::kResults);  // fits on a worker thread
        QVERIFY(wizard.computingResults());
        // Nothing may change the steps the worker reads.
        QVERIFY(!restartButtonOf(wizard, 0)->isEnabled());
        QVERIFY(!restartButtonOf(wizard, 1)->isEnabled());
        QVERIFY(ready.wait(30000));
        QVERIFY(ready.front().at(0).toBool());
        QVERIFY(wizard.result().has_value());
        QTemporaryDir dir;
        const QString path = dir.filePath("board.json");
        QCOMPARE(wizard.saveProfile(path), QString());
        const auto saved = imuwb::io::readCalibrationProfile(path.toStdString());
        imuwb::sim::SimulationSpec spec;
        spec.scenario = "workbench-demo";
        spec.sensor_profile = "raw";
        spec.rate_hz = 200.0;
        const auto sim = imuwb::sim::simulate(spec);
        const auto truth = imuwb::io::truthProfile(spec, sim.sensor, sim.session);
        // Exactly the fit the accelerometer step showed.
        QVERIFY(saved.accelerometer.has_value());
        QVERIFY((saved.accelerometer->bias_mps2 - shown.bias_mps2).norm() < 1e-9);
        QVERIFY((saved.accelerometer->scale - shown.scale).norm() < 1e-9);
        const auto c = imuwb::calib::compareProfiles(saved, truth);
        qInfo(
            "against the truth: hard iron %.3f %% of the field, soft iron %.3f %%, heading "
            "%.3f deg RMS, accelerometer bias %.3f mg, scale %.4f %%, misalignment %.4f deg",
            c.mag_hard_iron_err_pct_field.value_or(-1.0),
            c.mag_soft_iron_max_err_pct.value_or(-1.0), c.mag_heading_err_rms_deg.value_or(-1.0),
            c.accel_bias_max_err_mg.value_or(-1.0), c.accel_scale_max_err_pct.value_or(-1.0),
            c.accel_misalignment_max_err_deg.value_or(-1.0));
        QVERIFY2(c.mag_hard_iron_err_pct_field.value() < 0.3,
                 qPrintable(QString::number(*c.mag_hard_iron_err_pct_field)));
        QVERIFY(c.mag_soft_iron_max_err_pct.value() < 0.3);
        QVERIFY(c.mag_heading_err_rms_deg.value() < 0.5);
        QVERIFY2(c.accel_bias_max_err_mg.value() < 1.0,
                 qPrintable(QString::number(*c.accel_bias_max_err_mg)));
        QVERIFY(c.accel_scale_max_err_pct.value() < 0.05);
        QVERIFY(c.accel_misalignment_max_err_deg.value() < 0.05);
        QVERIFY(saved.gyroscope.has_value());
        QVERIFY(!saved.gyroscope_noise.has_value());  // 40 s: too short for the noise model
        QTest::qWait(200);                            // the layout, for the notes' new lines
        screenshot(&wizard, "wizard_5_results.png");

        QVERIFY(!session.filters().calibrated());
        wizard.applyToLiveStream();
        QVERIFY(session.filters().calibrated());
        // A native board does not echo: the wizard says so instead of claiming success.
        QSignalSpy echo(&session, &imuwb::device::LiveSession::calibrationEcho);
        wizard.sendToBoard();
        QVERIFY(echo.wait(8000));
        QCOMPARE(echo.front().at(0).toBool(), false);
    }

    // Issue 13, point 4: the optional Temperature step on the simulated board's thermal-soak
    // (a still board warming from 5 to 55 deg C over 40 min with a known cubic gyro bias per
    // axis), played up to 100 times faster on a real pty (about 30 times here) until it has
    // warmed 25 K: the dots grow while it records, Stop
    // fits on a worker thread, and the fitted curve is the truth's within 0.01 deg/s (plus
    // the bias wander the soak cannot tell apart from temperature, bounded as in
    // test_thermal_fit) and goes into the results' profile.
    void temperatureStepFitsTheBiasAgainstTemperature() {
        SimulatedBoard board;
        QVERIFY(board.start("native", {"--scenario", "thermal-soak", "--sensor", "raw", "--rate",
                                       "50", "--speed", "100"}));
        CalibrationWizard wizard(board.session);
        wizard.show();
        QVERIFY(QTest::qWaitForWindowExposed(&wizard));
        wizard.setStep(CalibrationWizard::kTemperature);
        wizard.startTemperatureRecording();
        auto* plot = wizard.findChild<imuwb::views::ThermalPlot*>();
        QVERIFY(plot);
        QTRY_VERIFY_WITH_TIMEOUT(wizard.temperature().spanK() > 5.0, 30000);
        QTest::qWait(400);
        QVERIFY(plot->binCount() >= 3 * 8);
        QVERIFY(wizard.temperature().recording());
        // 25 K is enough for the fit and comes early in the soak (it warms fastest at first).
        QTRY_VERIFY_WITH_TIMEOUT(wizard.temperature().spanK() > 25.0, 90000);
        wizard.stopTemperatureRecording();
        QTRY_VERIFY_WITH_TIMEOUT(!wizard.thermalFitRunning(), 30000);
        QVERIFY2(wizard.temperature().done(), wizard.temperature().refusal().c_str());
        QTest::qWait(400);
        QVERIFY(plot->curvePointCount() > 0);
        screenshot(&wizard, "wizard_4_temperature.png");
        QCOMPARE(wizard.temperature().samplesWithoutTemperature(), std::size_t{0});

        imuwb::sim::SimulationSpec spec;
        spec.scenario = "thermal-soak";
        spec.sensor_profile = "raw";
        spec.rate_hz = 50.0;
        const auto sim = imuwb::sim::simulate(spec);
        const auto& fit = wizard.temperature().fit()->calibration;
        double worst_dps = 0.0;
        for (double t = fit.min_C + 1.0; t <= fit.max_C - 1.0; t += 0.5) {
            // The bias wander's mean over the soak is part of the truth the curve can see.
            std::size_t k = 0;
            while (k + 1 < sim.session.samples.size() && sim.session.samples[k].temp_C < t) ++k;
            const imuwb::Vec3 truth = sim.session.true_gyro_bias_radps[k];
            worst_dps = std::max(
                worst_dps, (fit.gyroBias(t) - truth).cwiseAbs().maxCoeff() / imuwb::kRadPerDeg);
        }
        qInfo("thermal curve against the true bias: worst %.4f deg/s", worst_dps);
        QVERIFY2(worst_dps < 0.06, qPrintable(QString::number(worst_dps)));

        QSignalSpy ready(&wizard, &CalibrationWizard::resultsReady);
        wizard.setStep(CalibrationWizard::kResults);
        QVERIFY(ready.wait(30000));
        QVERIFY(ready.front().at(0).toBool());
        QVERIFY(wizard.result()->profile.thermal.has_value());
        QCOMPARE(wizard.result()->profile.thermal->gyro_radps[0].coefficients,
                 fit.gyro_radps[0].coefficients);
    }

    void wizardCalibratesFromAReplayedRecording() {
        // A bench session recorded first and calibrated afterwards: the replay, 20x faster.
        imuwb::sim::SimulationSpec spec;
        spec.scenario = "workbench-demo";
        spec.sensor_profile = "raw";
        spec.rate_hz = 200.0;
        spec.seed = 5;
        const auto sim = imuwb::sim::simulate(spec);
        ReplayedWizard fed(sim, 20.0);
        CalibrationWizard& wizard = *fed.wizard;
        imuwb::device::ReplaySession& replay = fed.replay;
        QTRY_VERIFY_WITH_TIMEOUT(wizard.magnetometer().done(), 30000);
        wizard.setStep(CalibrationWizard::kAccelerometer);
        QTRY_VERIFY_WITH_TIMEOUT(wizard.accelerometer().done(), 30000);
        wizard.setStep(CalibrationWizard::kGyroscope);
        wizard.startGyroRecording(40.0);
        QTRY_VERIFY_WITH_TIMEOUT(!wizard.gyroFitRunning() && wizard.gyroscope().done(), 30000);
        replay.pause();
        QVERIFY(wizard.computeResults());  // the synchronous form
        QVERIFY(wizard.result().has_value());
        const auto truth = imuwb::io::truthProfile(spec, sim.sensor, sim.session);
        const auto c = imuwb::calib::compareProfiles(wizard.result()->profile, truth);
        QVERIFY(c.mag_hard_iron_err_pct_field.value() < 0.3);
        QVERIFY(c.accel_bias_max_err_mg.value() < 1.0);
        QVERIFY(c.accel_misalignment_max_err_deg.value() < 0.05);
    }

    // A new user's walk found the CLI exporting and sending a fit that failed its quality gate
    // without a word; the wizard's Export and Send did the same. They now say it and ask, and
    // declining sends nothing.
    void aFailedFitIsNotSentOrExportedUnasked() {
        imuwb::sim::SimulationSpec spec;
        spec.scenario = "tumble";
        spec.sensor_profile = "raw";
        spec.duration_s = 30.0;  // too little of the sphere: "gaps 70.00 >= 15"
        const auto sim = imuwb::sim::simulate(spec);
        ReplayedWizard fed(sim, 50.0);
        CalibrationWizard& wizard = *fed.wizard;
        const imuwb::device::ReplaySession& replay = fed.replay;
        QTRY_VERIFY_WITH_TIMEOUT(replay.positionSeconds() >= replay.endSeconds() - 0.05, 30000);
        QVERIFY(wizard.computeResults());
        QVERIFY(wizard.result() && wizard.result()->magnetometer);
        QVERIFY(!wizard.result()->magnetometer->passed);
        QVERIFY2(wizard.failedGate().contains("gaps"), qPrintable(wizard.failedGate()));
        // Send, declined: nothing is sent, and the page says why.
        QLabel* status = nullptr;
        for (QLabel* l : wizard.findChildren<QLabel*>())
            if (l->objectName() == "actionStatus") status = l;
        QVERIFY(status);
        QTimer::singleShot(200, [] {
            if (QWidget* w = QApplication::activeModalWidget()) w->close();
        });
        wizard.sendToBoard();
        QVERIFY2(status->text().contains("failed its quality gate") &&
                     status->text().startsWith("not sent"),
                 qPrintable(status->text()));
        // An export taken anyway says so in its first line.
        const QString header = fed.dir.filePath("cal.h");
        QCOMPARE(wizard.exportTo("header", header), QString());
        QFile f(header);
        QVERIFY(f.open(QIODevice::ReadOnly));
        QVERIFY(f.readLine().contains("failed its quality gate"));
    }

    // A flight log's readings were corrected by the board's stored calibration (here
    // COMPASS_OFS_X=50): the wizard fed by its replay fits the residual on top of it. The CLI's
    // export refused it; the wizard exported it as the board's calibration without a word. It
    // now says so, refuses Export and Send, and records it when saving, as calibrate does.
    void aFitToAReplayedFlightLogIsNotExportedAsTheBoards() {
        imuwb::sim::SimulationSpec spec;
        spec.scenario = "tumble";
        spec.rate_hz = 100.0;
        spec.seed = 6;
        const imuwb::test::Bytes bytes = imuwb::test::arduPilotLog(
            imuwb::sim::simulate(spec).session, {{"COMPASS_OFS_X", 50.0}});
        QTemporaryDir dir;
        const QString log = dir.filePath("00000044.BIN");
        {
            QFile f(log);
            QVERIFY(f.open(QIODevice::WriteOnly));
            QCOMPARE(f.write(reinterpret_cast<const char*>(bytes.data()),
                             static_cast<qint64>(bytes.size())),
                     static_cast<qint64>(bytes.size()));
        }
        imuwb::device::LiveSession live;
        imuwb::device::ReplaySession replay;
        replay.open(log);
        CalibrationWizard wizard(live, &replay);
        wizard.show();
        replay.setSpeed(50.0);
        replay.play();
        QTRY_VERIFY_WITH_TIMEOUT(wizard.magnetometer().done(), 30000);
        replay.pause();
        QVERIFY(wizard.computeResults());
        const auto& corrected = wizard.result()->fitted_on_corrected_log;
        QVERIFY(corrected.count("magnetometer") == 1);
        QCOMPARE(corrected.at("magnetometer"), std::vector<std::string>{"COMPASS_OFS_X=50"});
        QVERIFY(corrected.count("accelerometer") == 0);  // that step took nothing
        QLabel* status = nullptr;
        for (QLabel* l : wizard.findChildren<QLabel*>())
            if (l->objectName() == "actionStatus") status = l;
        QVERIFY(status);
        const QString params = dir.filePath("cal.param");
        const QString refused = wizard.exportTo("ardupilot", params);
        QVERIFY2(refused.startsWith("not exported") && refused.contains("COMPASS_OFS_X=50"),
                 qPrintable(refused));
        QVERIFY(!QFile::exists(params));
        wizard.sendToBoard();
        QVERIFY2(status->text().startsWith("not sent") &&
                     status->text().contains(
                         "fitted to readings the board's stored calibration had already corrected"),
                 qPrintable(status->text()));
        for (QPushButton* b : wizard.findChildren<QPushButton*>())
            if (b->text().startsWith("Export") || b->text() == "Send to board" ||
                b->text() == "Save to registry")
                QVERIFY2(!b->isEnabled() && b->toolTip().startsWith("not the board's calibration"),
                         qPrintable(b->text() + ": " + b->toolTip()));
        // The Results page fits again on its own: its notes say it first.
        wizard.setStep(CalibrationWizard::kResults);
        QLabel* notes = nullptr;
        QTRY_VERIFY_WITH_TIMEOUT(
            [&] {
                for (QLabel* l : wizard.findChildren<QLabel*>())
                    if (l->text().contains("fitted to readings the board's stored calibration had "
                                           "already corrected"))
                        notes = l;
                return notes != nullptr && !wizard.computingResults();
            }(),
            30000);
        QVERIFY2(notes->text().contains("COMPASS_OFS_X=50"), qPrintable(notes->text()));
        screenshot(&wizard, "wizard-results-residual.png");
        const QString registry = "sqlite:" + dir.filePath("boards.sqlite");
        const QString not_saved = wizard.saveToRegistry("B1", registry);
        QVERIFY2(not_saved.contains("COMPASS_OFS_X=50"), qPrintable(not_saved));
        QVERIFY(!QFile::exists(dir.filePath("boards.sqlite")));
        // Saved, the profile says it, so the CLI's export refuses it too.
        const QString profile = dir.filePath("wizard.json");
        QCOMPARE(wizard.saveProfile(profile), QString());
        const auto saved =
            imuwb::io::logCorrectedSections(imuwb::io::readQualitySection(profile.toStdString()));
        QVERIFY(saved.count("magnetometer") == 1);
        QProcess cli;
        cli.start(IMUWB_CLI,
                  {"export", profile, "--format", "motioncal", "-o", dir.filePath("p.bin")});
        QVERIFY(cli.waitForFinished(30000));
        QCOMPARE(cli.exitCode(), 1);
        const QString said = cli.readAllStandardError();
        QVERIFY2(said.contains(
                     "was fitted to readings the board's stored calibration had already corrected"),
                 qPrintable(said));
        QVERIFY(!QFile::exists(dir.filePath("p.bin")));
        // Restarted and fed the board's own recording, the step forgets the log: exported.
        const QString recording = dir.filePath("recording.csv");
        imuwb::io::writeSessionCsv(imuwb::sim::simulate(spec).session, recording.toStdString());
        replay.open(recording);
        wizard.setStep(CalibrationWizard::kMagnetometer);
        QPushButton* restart = restartButtonOf(wizard, CalibrationWizard::kMagnetometer);
        QVERIFY(restart);
        // Disabled while the Results page's own fit reads the steps.
        QTRY_VERIFY_WITH_TIMEOUT(restart->isEnabled(), 30000);
        restart->click();
        QVERIFY(!wizard.magnetometer().done());
        replay.play();
        QTRY_VERIFY_WITH_TIMEOUT(wizard.magnetometer().done(), 30000);
        replay.pause();
        QVERIFY(wizard.computeResults());
        QVERIFY(wizard.result()->fitted_on_corrected_log.empty());
        QCOMPARE(wizard.exportTo("ardupilot", params), QString());
        QVERIFY(QFile::exists(params));
    }

    // The same for a live stream that says it is corrected: an ArduPilot board over MAVLink
    // (its HEARTBEAT, Decoder::readingsCorrectedBy). Measured before: the wizard fitted it and
    // exported the fit as the board's COMPASS_OFS_*, replacing the board's calibration with
    // what was left on top of it.
    void aFitToAnAutopilotsLiveStreamIsNotExportedAsTheBoards() {
        SimulatedBoard board;
        QVERIFY(board.start("mavlink", {"--autopilot", "ardupilot", "--scenario", "tumble",
                                        "--sensor", "raw", "--rate", "100", "--speed", "10"}));
        CalibrationWizard wizard(board.session);
        wizard.show();
        QTRY_VERIFY_WITH_TIMEOUT(wizard.magnetometer().done(), 60000);
        QVERIFY(wizard.computeResults());
        const auto& corrected = wizard.result()->fitted_on_corrected_log;
        QVERIFY(corrected.count("magnetometer") == 1);
        QCOMPARE(corrected.at("magnetometer"),
                 std::vector<std::string>{board.session.statistics().readings_corrected_by});
        QVERIFY2(corrected.at("magnetometer").front().find("ArduPilot") != std::string::npos,
                 corrected.at("magnetometer").front().c_str());
        QTemporaryDir dir;
        const QString params = dir.filePath("cal.param");
        const QString refused = wizard.exportTo("ardupilot", params);
        QVERIFY2(refused.startsWith("not exported") && refused.contains("ArduPilot streams"),
                 qPrintable(refused));
        QVERIFY(!QFile::exists(params));
    }

    // Issue 15, point 2 and 7, as measured: with no data the Results page kept Save / Export /
    // Send / Apply enabled, "Fit again" gave no feedback, the pose guide said "tilted 8/6" and
    // the fit "1 poses".
    void resultsActionsWaitForAFit() {
        imuwb::device::LiveSession live;
        CalibrationWizard wizard(live);
        wizard.show();
        wizard.setStep(CalibrationWizard::kResults);
        auto* pages = wizard.findChild<QStackedWidget*>();
        QLabel* status = nullptr;
        const auto fitSaidNothing = [&] {
            for (QLabel* l : pages->widget(CalibrationWizard::kResults)->findChildren<QLabel*>())
                if (l->text().startsWith("no fit at")) status = l;
            return status != nullptr;
        };
        // The page says when it last tried to fit (the worker's end is delivered to it).
        QTRY_VERIFY_WITH_TIMEOUT(fitSaidNothing(), 10000);
        QVERIFY(!wizard.result());
        QPushButton* fit_again = nullptr;
        QStringList enabled;
        for (QPushButton* b :
             pages->widget(CalibrationWizard::kResults)->findChildren<QPushButton*>()) {
            if (b->text() == "Fit again")
                fit_again = b;
            else if (b->isEnabled())
                enabled << b->text();
        }
        QVERIFY2(enabled.isEmpty(), qPrintable(enabled.join(", ")));
        QVERIFY(fit_again && fit_again->isEnabled());
        fit_again->click();
        QCOMPARE(status->text(), QString("fitting the collected steps ..."));
        QTRY_VERIFY_WITH_TIMEOUT(status->text().startsWith("no fit at"), 10000);

        imuwb::views::PoseGuide guide;
        guide.setPoses({}, 2, 6);
        QCOMPARE(guide.tiltedText(), QString("tilted 2 of 6"));
        guide.setPoses({}, 8, 6);
        QCOMPARE(guide.tiltedText(), QString("tilted: 8 taken"));
        QCOMPARE(QString::fromStdString(imuwb::wizard::counted(1, "pose")), QString("1 pose"));
        QCOMPARE(QString::fromStdString(imuwb::wizard::counted(6, "pose")), QString("6 poses"));
    }

    // Issue 15, point 6: with the demo board nothing said what it was doing or when the next
    // part came; lingering on a step meant waiting for the loop.
    void demoTimelineSaysWhatTheBoardDoesAndSkips() {
        imuwb::device::DemoBoard board;
        const QString pty =
            board.start(IMUWB_CLI, {"--protocol", "native", "--scenario", "workbench-demo",
                                    "--rate", "100", "--speed", "4", "--wait-for-reader"});
        QVERIFY2(!pty.isEmpty(), qPrintable(board.error()));
        imuwb::device::LiveSession live;
        imuwb::device::SerialSettings link;
        link.port = pty;
        live.open(link, "native");
        CalibrationWizard wizard(live);
        QVERIFY(wizard.demoTimelineText().isEmpty());  // no demo board, no line
        wizard.setDemoBoard(&board);
        wizard.show();
        QTRY_VERIFY_WITH_TIMEOUT(board.positionNow().has_value(), 5000);
        QString text = wizard.demoTimelineText();
        QVERIFY2(text.contains("now <b>tumble</b> (part 1 of 4") &&
                     text.contains("next: <b>six-pose</b> in") && text.contains("at 4x speed") &&
                     text.contains("That is what this step needs"),
                 qPrintable(text));
        wizard.setStep(CalibrationWizard::kAccelerometer);
        text = wizard.demoTimelineText();
        QVERIFY2(text.contains("This step needs <b>six-pose</b>: it starts in"), qPrintable(text));
        QPushButton* skip = nullptr;
        for (QPushButton* b : wizard.findChildren<QPushButton*>())
            if (b->text() == "Skip to next part") skip = b;
        QVERIFY(skip && skip->isVisible() && skip->isEnabled());
        skip->click();
        QTRY_VERIFY_WITH_TIMEOUT(wizard.demoTimelineText().contains("That is what this step needs"),
                                 5000);
        QVERIFY(wizard.demoTimelineText().contains("now <b>six-pose</b> (part 2 of 4"));
        wizard.setStep(CalibrationWizard::kTemperature);  // the demo plays no thermal soak
        QVERIFY2(wizard.demoTimelineText().contains("does not play"),
                 qPrintable(wizard.demoTimelineText()));
        live.close();
    }

    void motionCalBoardEchoesTheWizardsProfile() {
        SimulatedBoard board;
        QVERIFY(
            board.start("motioncal", {"--scenario", "tumble", "--sensor", "raw", "--rate", "100"}));
        imuwb::device::LiveSession& session = board.session;
        imuwb::calib::CalibrationProfile profile;
        imuwb::calib::MagnetometerCalibration m;
        m.hard_iron_uT = imuwb::Vec3(12.5, -3.25, 40.0);
        m.field_norm_uT = 48.5;
        profile.magnetometer = m;
        QSignalSpy echo(&session, &imuwb::device::LiveSession::calibrationEcho);
        QTest::qWait(300);
        session.sendCalibration(profile);
        QVERIFY(echo.wait(8000));
        QVERIFY2(echo.front().at(0).toBool(), qPrintable(echo.front().at(1).toString()));
    }
};

int main(int argc, char** argv) {
    // Without an X server QApplication would abort: start offscreen so the test can skip.
    if (qEnvironmentVariableIsEmpty("DISPLAY") && qEnvironmentVariableIsEmpty("QT_QPA_PLATFORM"))
        qputenv("QT_QPA_PLATFORM", "offscreen");
    imuwb::views::VtkView::configureDefaultSurfaceFormat();
    QApplication app(argc, argv);
    qRegisterMetaType<imuwb::device::LiveBatch>();
    TestCalibrationWizard test;
    return QTest::qExec(&test, argc, argv);
}
#include "test_calibration_wizard.moc"
