// SPDX-License-Identifier: GPL-3.0-or-later
#include "imuwb/views/sensor_plots.h"

#include <qcustomplot.h>
#include <QLabel>
#include <QVBoxLayout>
#include <cmath>
#include <numbers>

#include "imuwb/views/plot_style.h"

namespace imuwb::views {

SensorPlots::SensorPlots(QWidget* parent) : QWidget(parent), cursor_(new QLabel(this)) {
    auto* layout = new QVBoxLayout(this);
    layout->setContentsMargins(0, 0, 0, 0);
    const char* labels[3] = {"acc [m/s²]", "gyro [°/s]", "mag [µT]"};
    for (int k = 0; k < 3; ++k) {
        plots_[k] = new QCustomPlot(this);
        stylePlot(plots_[k], labels[k]);
        for (int i = 0; i < 3; ++i) {
            QCPGraph* g = plots_[k]->addGraph();
            g->setName(QString("xyz").mid(i, 1));
            g->setPen(QPen(axisColour(i), 1.2));
        }
        // Three plots share the height: one time label, at the bottom; each its legend above
        // it; tall enough for their tick labels and titles.
        if (k < 2) plots_[k]->xAxis->setLabel("");
        QFont small = plots_[k]->legend->font();
        small.setPointSizeF(small.pointSizeF() * 0.8);
        plots_[k]->legend->setFont(small);
        legendAbovePlot(plots_[k]);
        plots_[k]->setMinimumHeight(110);
        layout->addWidget(plots_[k], 1);
        addCursorReadout(plots_[k], cursor_);
        addYRangeMenu(plots_[k]);
    }
    alignLeftMargins({plots_[0], plots_[1], plots_[2]});
    cursor_->setText("move the mouse over a plot for its values");
    layout->addWidget(cursor_);
    timer_.setInterval(50);
    connect(&timer_, &QTimer::timeout, this, &SensorPlots::redraw);
    timer_.start();
}

void SensorPlots::append(const ImuSample& s) {
    if (paused_) return;
    bool new_stream = false;
    const double t = continuedTime(s.t_s, last_t_, offset_s_, new_stream);
    if (new_stream) {
        for (QCustomPlot* p : plots_)
            for (int i = 0; i < p->graphCount(); ++i)
                p->graph(i)->addData(last_t_ + 0.5 * kStreamGap_s, qQNaN());
        last_mag_t_ = -std::numeric_limits<double>::infinity();
    }
    if (!std::isfinite(first_t_)) first_t_ = t;
    // A magnetometer slower than the IMU has a reading on some samples and zero between
    // (imu_sample.h): its readings are drawn, each thinned to kPlotPointsPerSecond on its own
    // (thinned with the IMU's samples, most would be dropped).
    if (s.hasMagnetometerReading() && t - last_mag_t_ >= 1.0 / kPlotPointsPerSecond) {
        for (int i = 0; i < 3; ++i) plots_[2]->graph(i)->addData(t, s.mag_uT(i));
        last_mag_t_ = t;
        dirty_ = true;
    }
    if (!new_stream && t - last_t_ < 1.0 / kPlotPointsPerSecond) return;
    const Vec3 values[2] = {s.acc_mps2, s.gyro_radps * (180.0 / std::numbers::pi)};
    for (int k = 0; k < 2; ++k)
        for (int i = 0; i < 3; ++i) plots_[k]->graph(i)->addData(t, values[k](i));
    last_t_ = t;
    dirty_ = true;
}

QString SensorPlots::exportWindow(const QString& base) {
    return exportPlots(this, {plots_[0], plots_[1], plots_[2]}, base);
}

void SensorPlots::clear() {
    for (QCustomPlot* p : plots_)
        for (int i = 0; i < p->graphCount(); ++i) p->graph(i)->data()->clear();
    last_t_ = first_t_ = last_mag_t_ = -std::numeric_limits<double>::infinity();
    offset_s_ = 0.0;
    dirty_ = true;
}

void SensorPlots::redraw() {
    if (!dirty_ || paused_ || !std::isfinite(last_t_)) return;
    // Kept to a little more than the window whether shown or not: in a hidden tab a long
    // replay grew all nine graphs without bound.
    for (QCustomPlot* p : plots_)
        for (int i = 0; i < p->graphCount(); ++i)
            p->graph(i)->data()->removeBefore(last_t_ - 3.0 * window_s_);
    if (!isVisible()) return;  // still dirty: drawn when shown
    dirty_ = false;
    for (QCustomPlot* p : plots_) {
        const auto [from, to] = timeWindow(first_t_, last_t_, window_s_);
        p->xAxis->setRange(from, to);
        autoscaleY(p, 0.1, 0.1);
        fitTickCount(p);
        p->replot(QCustomPlot::rpQueuedReplot);
    }
    timer_.setInterval(redrawIntervalMs({plots_[0], plots_[1], plots_[2]}));
}

}  // namespace imuwb::views
