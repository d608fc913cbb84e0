// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// The workbench's main window: the connection panel (port list and typed path, baud, protocol,
// connect, live statistics, record), the filter panel, the replay bar, the 3-D attitude, the
// attitude and sensor plots, and the calibration wizard. The data comes from a LiveSession or
// a ReplaySession (app/device), one at a time: the window only shows it. Layout and settings
// are remembered (QSettings, saveState).

#include <QElapsedTimer>
#include <QMainWindow>
#include <QTimer>
#include <optional>

namespace imuwb::device {
class LiveSession;
class ReplaySession;
class DemoBoard;
class ReferenceDevice;
class BenchConnections;
struct LiveBatch;
}  // namespace imuwb::device

class QComboBox;
class QLineEdit;
class QSpinBox;
class QLabel;
class QPushButton;
class QMenu;
class QSplitter;
class QDoubleSpinBox;
class QCustomPlot;

namespace imuwb::views {

class AttitudeView;
class AttitudePlots;
class SensorPlots;
class FilterPanel;
class ReplayBar;
class CalibrationWizard;
class ReferencePanel;
class BenchPanel;

class MainWindow : public QMainWindow {
    Q_OBJECT
  public:
    MainWindow(device::LiveSession& session, device::ReplaySession& replay,
               QWidget* parent = nullptr);
    ~MainWindow() override;
    // Fills in the port (and the baud rate, when given) and connects.
    void connectTo(const QString& port, const QString& protocol = "auto",
                   std::optional<qint32> baud_bps = std::nullopt);
    // The reference device on a second port (reference_device.h): the board's batches go
    // through it, joined with its aligned attitude, before the plots see them.
    device::ReferenceDevice* referenceDevice() const { return reference_; }
    ReferencePanel* referencePanel() const { return reference_panel_; }
    // The further boards of the bench (the Bench dock), each on its own port with its own
    // wizard; the main connection feeds the views.
    device::BenchConnections* benchBoards() const { return bench_; }
    BenchPanel* benchPanel() const { return bench_panel_; }
    AttitudeView* attitudeView() const { return view_; }
    AttitudePlots* plots() const { return plots_; }
    FilterPanel* filterPanel() const { return filter_panel_; }
    ReplayBar* replayBar() const { return replay_bar_; }
    // Opens (once) and shows the calibration wizard.
    CalibrationWizard* showCalibrationWizard();
    // Loads a profile that corrects the live stream and the replay; false with the reason
    // shown when it cannot be read.
    bool loadCalibration(const QString& path);
    // Unattended (--quit-after, --screenshot: a script or a test runs it): an error goes to
    // stderr and the status bar, never into a modal dialog that nobody will close.
    void setUnattended(bool unattended) { unattended_ = unattended; }
    bool unattended() const { return unattended_; }
    // An error for the user: a dialog, or stderr and the status bar when unattended.
    void warn(const QString& title, const QString& text);
    std::uint64_t samplesShown() const { return samples_shown_; }
    // Where Record writes (remembered): by default Documents/imu-workbench, or the application
    // data folder where there is no Documents; created when a recording starts.
    QString recordingFolder() const;
    void setRecordingFolder(const QString& folder);
    // Starts or stops a recording (the Record button).
    void toggleRecording();
    bool recording() const;
    // Help > Keyboard shortcuts and Help > About, as text.
    QString shortcutsText() const;
    QString aboutText() const;
    // The demo's simulated board: the wizard shows its timeline and can skip its parts.
    void setDemoBoard(device::DemoBoard* board);
    // "attitude" or "sensors": which plots are in front.
    void showPlots(const QString& which);
    // Named layouts, like PlotJuggler's (View > Layouts; main_window_layouts.cpp): the docks and
    // toolbars, the 3-D/plots split, the plots in front, the time window, the ±180° angle axis
    // and each plot's fixed y range, kept in QSettings under layouts/NAME. A name is 1 to 40
    // characters without / or \ (layoutNameError says why one is refused).
    static QString layoutNameError(const QString& name);
    // "" when saved, else why not (the name, and nothing is written).
    QString saveLayout(const QString& name);
    // false when there is no layout of that name.
    bool restoreLayout(const QString& name);
    void deleteLayout(const QString& name);
    QStringList layoutNames() const;

  protected:
    void closeEvent(QCloseEvent* e) override;

  private:
    void buildConnectionPanel();
    void buildMenus();
    void rebuildLayoutsMenu();
    QMenu* layouts_menu_ = nullptr;
    QSplitter* split_ = nullptr;
    QDoubleSpinBox* window_length_ = nullptr;
    QPushButton* fixed_angles_ = nullptr;
    // Every time plot, for the layouts' fixed y ranges, in a fixed order.
    QList<QCustomPlot*> timePlots() const;
    void showCalibrationState(const QString& what);
    void toggleConnection();
    void refreshPorts();
    void onBatch(const device::LiveBatch& batch);
    void filtersChanged();
    void updateStatistics();

    device::LiveSession& session_;
    device::ReplaySession& replay_;
    FilterPanel* filter_panel_ = nullptr;
    ReplayBar* replay_bar_ = nullptr;
    CalibrationWizard* wizard_ = nullptr;
    device::DemoBoard* demo_board_ = nullptr;
    device::ReferenceDevice* reference_ = nullptr;
    ReferencePanel* reference_panel_ = nullptr;
    void buildReferencePanel();
    device::BenchConnections* bench_ = nullptr;
    BenchPanel* bench_panel_ = nullptr;
    void buildBenchPanel(class QDockWidget* beside);
    QLabel* calibration_ = nullptr;
    AttitudeView* view_ = nullptr;
    AttitudePlots* plots_ = nullptr;
    SensorPlots* sensors_ = nullptr;
    class QTabWidget* tabs_ = nullptr;
    QComboBox *port_ = nullptr, *baud_ = nullptr, *protocol_ = nullptr;
    // The sensor's rotation on the board: a spec of board_rotation.h, listed or typed.
    QComboBox* board_rotation_ = nullptr;
    // MAVLink: the vehicle (0 = the first that sends IMU data) and the signing key.
    QSpinBox* mavlink_system_ = nullptr;
    QLineEdit* mavlink_key_ = nullptr;
    QLabel* source_ = nullptr;     // what the decoder chose and what else it saw
    bool ever_connected_ = false;  // since Connect was last pressed
    void applyBoardRotation(const QString& spec);
    QPushButton *connect_ = nullptr, *record_ = nullptr;
    QLabel *rate_ = nullptr, *lost_ = nullptr, *rejected_ = nullptr, *recording_ = nullptr;
    QLabel* state_ = nullptr;
    QTimer stats_timer_;
    QElapsedTimer record_clock_;
    QString record_name_;
    std::uint64_t samples_shown_ = 0;
    bool unattended_ = false;
};

}  // namespace imuwb::views
