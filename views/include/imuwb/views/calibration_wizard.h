// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// The guided calibration: magnetometer (a tumble, with the live cloud, coverage and refit),
// accelerometer (still poses with a countdown), gyro (a timed still recording and its Allan
// deviation), temperature (optional: the bias against temperature of a still board warming
// through 10 K or more, and the fitted curves), then the results with every parameter's standard
// deviation, saving, the exports, sending to the board and applying the profile to the live stream.
// The step being shown takes the raw samples of the live stream and of a replay as it plays (a
// bench recording calibrated afterwards); all collecting and fitting is app/wizard's
// (magnetometer_step.h, accelerometer_step.h, gyroscope_step.h, temperature_step.h,
// wizard_result.h).

#include <QDialog>
#include <QFutureWatcher>
#include <QTimer>
#include <memory>
#include <optional>

#include "imuwb/wizard/wizard_result.h"

class QLabel;
class QListWidget;
class QProgressBar;
class QPushButton;
class QStackedWidget;
class QTableWidget;
class QDoubleSpinBox;

namespace imuwb::device {
class LiveSession;
class ReplaySession;
class DemoBoard;
struct LiveBatch;
}  // namespace imuwb::device

namespace imuwb::views {

class MagnetometerCloudView;
class PoseGuide;
class AllanPlot;
class ThermalPlot;

class CalibrationWizard : public QDialog {
    Q_OBJECT
  public:
    enum Step {
        kMagnetometer = 0,
        kAccelerometer = 1,
        kGyroscope = 2,
        kTemperature = 3,
        kResults = 4
    };
    // Send and apply go to the live session; `replay`, when given, is a second source.
    explicit CalibrationWizard(device::LiveSession& session,
                               device::ReplaySession* replay = nullptr, QWidget* parent = nullptr);
    ~CalibrationWizard() override;

    Step step() const;
    void setStep(Step step);
    const wizard::MagnetometerStep& magnetometer() const { return magnetometer_; }
    const wizard::AccelerometerStep& accelerometer() const { return accelerometer_; }
    // The gyro step. While gyroFitRunning() a worker thread writes its fit: read it after.
    const wizard::GyroscopeStep& gyroscope() const { return *gyroscope_; }
    bool gyroFitRunning() const { return gyro_fit_.isRunning(); }
    // A new recording; a fit still running keeps the recording it fits.
    void startGyroRecording(double seconds);
    // The temperature step. While thermalFitRunning() a worker thread writes its fit.
    const wizard::TemperatureStep& temperature() const { return *temperature_; }
    bool thermalFitRunning() const { return thermal_fit_.isRunning(); }
    // A new recording (the old one's samples are dropped), and its end: the fit then runs on a
    // worker thread.
    void startTemperatureRecording();
    void stopTemperatureRecording();
    // Fits what the steps collected (wizard_result.h) and waits; false with the reason shown
    // when no step has data.
    bool computeResults();
    // The same on a worker thread (what the Results page and "Fit again" do), from a snapshot
    // of the steps; after a running gyro fit when there is one. resultsReady() follows. While
    // it runs the steps take no samples and their restart controls are disabled.
    void startResults();
    bool computingResults() const { return results_fit_.isRunning() || results_after_step_fit_; }
    const std::optional<wizard::WizardResult>& result() const { return result_; }
    // Writes the profile (atomically); "" on success, else the error, which is also shown.
    QString saveProfile(const QString& path);
    // The board this wizard calibrates (a bench of several boards: one wizard per board): shown
    // in the title, written into the profile ("board") and the id it is saved under in the
    // registry. Empty: the board is not known (the user gives an id when saving).
    void setBoardId(const QString& board_id);
    QString boardId() const { return board_id_; }
    // Saves the profile into the board registry (board_registry.h) under `board_id` (default:
    // boardId()) at `location` (default: registry/location in the settings, else the default
    // file); "" on success, else the error (an id out of range, no fit, the registry's reason),
    // which is also shown. Nothing is written on an error.
    QString saveToRegistry(const QString& board_id = {}, const QString& location = {});
    void applyToLiveStream();
    // Both ask first when the fit failed its quality gate (failedGate), as the CLI refuses
    // without --accept-failed; declined, nothing leaves and the page says why. Both refuse a
    // section fitted to corrected readings (a replayed flight log's, an autopilot's live stream:
    // residualRefusal), as the
    // CLI's export does; Save records it (io::kLogCorrectedKey), Save to registry refuses it.
    void sendToBoard();
    // Writes the profile as "header" (C) or "ardupilot" parameters to `path`, a failed gate
    // said in its first line; "" on success, else the error, which is also shown.
    QString exportTo(const QString& kind, const QString& path);
    // "magnetometer (fail: ...)" when the fit failed its quality gate, else "".
    QString failedGate() const;
    // The demo's simulated board: a line above the steps says what it plays now, whether
    // that is what the step shown needs, and when the next part starts (wall-clock seconds,
    // at the board's speed), with "Skip to next part". Hidden without one.
    void setDemoBoard(device::DemoBoard* board);
    QString demoTimelineText() const;

  signals:
    // The profile now corrects the live stream.
    void profileApplied(const QString& description);
    void resultsReady(bool fitted);

  private:
    QWidget* buildMagnetometerPage();
    QWidget* buildAccelerometerPage();
    QWidget* buildGyroscopePage();
    QWidget* buildTemperaturePage();
    QWidget* buildResultsPage();
    void onBatch(const device::LiveBatch& batch);
    // Into the step shown; `replayed`: the session the replay played it from (its corrections
    // go with the step, corrected_readings.h), null for the live stream.
    void collect(const device::LiveBatch& batch, const Session* replayed);
    // Why the result must not leave as the board's calibration (io::logResidualRefusal), or "".
    QString residualRefusal(bool magnetometer_only) const;
    void refresh();
    void refreshMagnetometer();
    void refreshAccelerometer();
    void refreshGyroscope();
    void refreshTemperature();
    // A step's fit finished: the results fit that waited for it may start.
    void onStepFitFinished();
    void showResults();
    // Takes a finished fit's outcome into result_ and the page.
    void takeResult(std::optional<wizard::WizardResult> result, const QString& error);
    void exportAs(const QString& kind);
    // True when the fit passed, or the user takes it anyway; `what`: "Export" or "Send".
    bool acceptFailedFit(const QString& what);
    // Enables the controls that change a step only while no fit reads it.
    void updateControls();

    device::LiveSession& session_;
    wizard::MagnetometerStep magnetometer_;
    wizard::AccelerometerStep accelerometer_;
    // Shared with the worker that fits it and with a results snapshot; a new recording is a
    // new object, so neither ever sees it change.
    std::shared_ptr<wizard::GyroscopeStep> gyroscope_ = std::make_shared<wizard::GyroscopeStep>();
    std::shared_ptr<wizard::TemperatureStep> temperature_ =
        std::make_shared<wizard::TemperatureStep>();
    std::optional<wizard::WizardResult> result_;
    // The corrections already in the readings each step collected (a replayed flight log's,
    // an autopilot's live stream's).
    wizard::StepReadings fed_by_;
    QTimer refresh_;
    bool dirty_ = false;

    device::DemoBoard* demo_ = nullptr;
    QWidget* demo_bar_ = nullptr;
    QLabel* demo_text_ = nullptr;
    QPushButton* demo_skip_ = nullptr;
    void refreshDemoTimeline();

    QListWidget* steps_ = nullptr;
    QStackedWidget* pages_ = nullptr;
    QPushButton *back_ = nullptr, *next_ = nullptr;
    // Magnetometer page.
    MagnetometerCloudView* cloud_ = nullptr;
    QProgressBar* mag_progress_ = nullptr;
    QLabel *mag_quality_ = nullptr, *mag_hints_ = nullptr;
    // Accelerometer page.
    PoseGuide* poses_ = nullptr;
    QProgressBar* acc_progress_ = nullptr;
    QLabel *countdown_ = nullptr, *acc_fit_ = nullptr, *acc_hints_ = nullptr;
    QTableWidget* acc_residuals_ = nullptr;
    // Gyro page.
    QDoubleSpinBox* gyro_seconds_ = nullptr;
    QPushButton* gyro_start_ = nullptr;
    QPushButton *mag_restart_ = nullptr, *acc_restart_ = nullptr, *fit_again_ = nullptr;
    QProgressBar* gyro_progress_ = nullptr;
    QLabel *gyro_status_ = nullptr, *gyro_hints_ = nullptr;
    AllanPlot* allan_ = nullptr;
    bool gyro_plotted_ = false;
    // The gyro fit runs on a worker thread (hours of data take seconds).
    QFutureWatcher<void> gyro_fit_;
    // Temperature page.
    QPushButton* temp_record_ = nullptr;
    QProgressBar* temp_progress_ = nullptr;
    QLabel *temp_status_ = nullptr, *temp_hints_ = nullptr;
    ThermalPlot* thermal_plot_ = nullptr;
    QFutureWatcher<void> thermal_fit_;
    // The results fit on a worker thread: the result, or the reason there is none.
    struct ResultsOutcome {
        std::optional<wizard::WizardResult> result;
        QString error;
    };
    QFutureWatcher<ResultsOutcome> results_fit_;
    bool results_after_step_fit_ = false;  // the results fit waits for a step's fit
    // Results page.
    QTableWidget* parameters_ = nullptr;
    QLabel *notes_ = nullptr, *action_status_ = nullptr;
    QString board_id_;
    QPushButton* save_registry_ = nullptr;
    QPushButton *save_ = nullptr, *export_header_ = nullptr, *export_ardupilot_ = nullptr,
                *send_ = nullptr, *apply_ = nullptr;
    int fits_done_ = 0;  // Fit again says which fit the page shows
};

}  // namespace imuwb::views
