// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// The raw (calibrated, when a profile is applied) sensor streams: accelerometer [m/s^2], gyro
// [deg/s] and magnetometer [uT], x y z each, over a sliding window; redrawn at 20 Hz.

#include <QTimer>
#include <QWidget>
#include <limits>

#include "imuwb/imu_sample.h"

class QCustomPlot;
class QLabel;

namespace imuwb::views {

class SensorPlots : public QWidget {
    Q_OBJECT
  public:
    explicit SensorPlots(QWidget* parent = nullptr);
    void append(const ImuSample& sample);
    void clear();
    void setWindowSeconds(double seconds) { window_s_ = std::max(1.0, seconds); }
    void setPaused(bool paused) { paused_ = paused; }
    // The plots as shown, as BASE.png and BASE.csv (plot_style.h); "" or the reason.
    QString exportWindow(const QString& base);
    // acc, gyro, mag, for the layouts' y ranges (plot_style.h's yRangeFixed) and tests.
    QList<QCustomPlot*> timePlots() const { return {plots_[0], plots_[1], plots_[2]}; }

  private:
    void redraw();
    QCustomPlot* plots_[3];
    QLabel* cursor_;
    QTimer timer_;
    double window_s_ = 10.0, last_t_ = -std::numeric_limits<double>::infinity();
    double first_t_ = -std::numeric_limits<double>::infinity();  // of the data since clear()
    // The last magnetometer point: a slower magnetometer's readings are thinned on their own.
    double last_mag_t_ = -std::numeric_limits<double>::infinity();
    double offset_s_ = 0.0;  // plot time - stream time (plot_style.h's continuedTime)
    bool paused_ = false, dirty_ = false;
};

}  // namespace imuwb::views
