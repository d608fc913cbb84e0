// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// The workbench's main window: the connection panel (port list and typed path, baud, protocol,
// connect, live statistics, record), the filter choice, the 3-D attitude and the attitude
// plots. The data comes from a LiveSession (app/device): the window only shows it. Layout and
// settings are remembered (QSettings, saveState).

#include <QElapsedTimer>
#include <QMainWindow>
#include <QTimer>

namespace imuwb::device {
class LiveSession;
struct LiveBatch;
}  // namespace imuwb::device

class QComboBox;
class QLabel;
class QPushButton;

namespace imuwb::views {

class AttitudeView;
class AttitudePlots;
class SensorPlots;

class MainWindow : public QMainWindow {
    Q_OBJECT
  public:
    explicit MainWindow(device::LiveSession& session, QWidget* parent = nullptr);
    ~MainWindow() override;
    // Fills in the port and connects (the demo's simulated board).
    void connectTo(const QString& port, const QString& protocol = "auto");
    AttitudeView* attitudeView() const { return view_; }
    AttitudePlots* plots() const { return plots_; }
    std::uint64_t samplesShown() const { return samples_shown_; }
    // "attitude" or "sensors": which plots are in front.
    void showPlots(const QString& which);

  protected:
    void closeEvent(QCloseEvent* e) override;

  private:
    void buildConnectionPanel();
    void toggleConnection();
    void toggleRecording();
    void refreshPorts();
    void onBatch(const device::LiveBatch& batch);
    void updateStatistics();

    device::LiveSession& session_;
    AttitudeView* view_ = nullptr;
    AttitudePlots* plots_ = nullptr;
    SensorPlots* sensors_ = nullptr;
    class QTabWidget* tabs_ = nullptr;
    QComboBox *port_ = nullptr, *baud_ = nullptr, *protocol_ = nullptr, *filter_ = nullptr;
    QPushButton *connect_ = nullptr, *record_ = nullptr;
    QLabel *rate_ = nullptr, *lost_ = nullptr, *rejected_ = nullptr, *recording_ = nullptr;
    QLabel* state_ = nullptr;
    QTimer stats_timer_;
    QElapsedTimer record_clock_;
    QString record_name_;
    std::uint64_t samples_shown_ = 0;
};

}  // namespace imuwb::views
