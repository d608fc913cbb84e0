// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Time plots of the attitude (QCustomPlot): roll, pitch and yaw of the estimate (solid) against
// the reference (dashed) and, when a second filter runs, its estimate (dotted); the total angle
// error of each under them (orientation_error.h), and the RMSE over the window. A sliding window of
// `windowSeconds`; pause freezes it (zoom and pan with the mouse then); redrawn at 20 Hz, never per
// sample.

#include <QTimer>
#include <QWidget>
#include <limits>
#include <optional>

#include "imuwb/frames.h"

class QCustomPlot;
class QLabel;

namespace imuwb::views {

class AttitudePlots : public QWidget {
    Q_OBJECT
  public:
    explicit AttitudePlots(QWidget* parent = nullptr);
    void append(double t_s, const Quat& estimate, const std::optional<Quat>& reference,
                const std::optional<Quat>& comparison = std::nullopt);
    // Names in the legend and the RMSE line ("robust", "paper"); "" hides the comparison.
    void setFilterNames(const QString& main, const QString& comparison);
    // Empties the plots; until then a new stream goes on after the old data.
    void clear();
    void setWindowSeconds(double seconds);
    double windowSeconds() const { return window_s_; }
    void setPaused(bool paused);
    bool paused() const { return paused_; }
    // The angle axis at a fixed +-180 deg; otherwise (the default) zoomed to the data shown.
    void setAngleRangeFixed(bool fixed);
    // The plots as shown, as BASE.png and BASE.csv (plot_style.h); "" or the reason.
    QString exportWindow(const QString& base);
    // The two plots, for tests of their geometry and ranges.
    const QCustomPlot* anglePlot() const { return angles_; }
    // Both, for the layouts' y ranges (plot_style.h's yRangeFixed).
    QList<QCustomPlot*> timePlots() const { return {angles_, error_}; }
    const QCustomPlot* errorPlot() const { return error_; }
    // Over the samples in the window that have a reference; nullopt without any.
    std::optional<double> windowRmseDeg(int filter = 0) const;
    // The seconds that RMSE covers: the window, or less when the data with a reference began
    // inside it (a short file; a reference that joined late); nullopt without any.
    std::optional<double> windowRmseSpanSeconds() const;
    // The line under the plots: the RMSE of each filter and the seconds it covers.
    QString rmseText() const;
    // Points held by the estimate's and the reference's roll graph (for tests).
    int estimatePoints() const;
    int referencePoints() const;

  private:
    void redraw();
    QCustomPlot* angles_;
    QCustomPlot* error_;
    QLabel* rmse_;
    QLabel* cursor_;
    QTimer timer_;
    QString main_name_ = "estimate", comparison_name_;
    double window_s_ = 20.0;
    double last_t_ = -std::numeric_limits<double>::infinity();
    double first_t_ = -std::numeric_limits<double>::infinity();  // of the data since clear()
    double offset_s_ = 0.0;  // plot time - stream time (plot_style.h's continuedTime)
    bool paused_ = false, dirty_ = false, angle_range_fixed_ = false;
};

}  // namespace imuwb::views
