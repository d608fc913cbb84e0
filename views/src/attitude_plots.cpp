// SPDX-License-Identifier: GPL-3.0-or-later
#include "imuwb/views/attitude_plots.h"

#include <qcustomplot.h>
#include <QLabel>
#include <QVBoxLayout>
#include <cmath>
#include <numbers>

#include "imuwb/orientation_error.h"
#include "imuwb/views/plot_style.h"

namespace imuwb::views {

namespace {
constexpr double kDeg = 180.0 / std::numbers::pi;
}  // namespace

AttitudePlots::AttitudePlots(QWidget* parent)
    : QWidget(parent),
      angles_(new QCustomPlot(this)),
      error_(new QCustomPlot(this)),
      rmse_(new QLabel(this)) {
    auto* layout = new QVBoxLayout(this);
    layout->setContentsMargins(0, 0, 0, 0);
    layout->addWidget(angles_, 3);
    layout->addWidget(error_, 2);
    layout->addWidget(rmse_);
    stylePlot(angles_, "angle [deg]");
    stylePlot(error_, "error [deg]");
    const char* names[3] = {"roll", "pitch", "yaw"};
    for (int i = 0; i < 3; ++i) {
        QCPGraph* g = angles_->addGraph();
        g->setName(QString("%1 estimate").arg(names[i]));
        g->setPen(QPen(axisColour(i), 1.5));
    }
    for (int i = 0; i < 3; ++i) {
        QCPGraph* g = angles_->addGraph();
        g->setName(QString("%1 reference").arg(names[i]));
        g->setPen(QPen(axisColour(i), 1.2, Qt::DashLine));
    }
    angles_->legend->setVisible(true);
    angles_->yAxis->setRange(-180, 180);
    QCPGraph* e = error_->addGraph();
    e->setName("total angle error");
    e->setPen(QPen(QColor(240, 200, 80), 1.5));
    error_->yAxis->setRange(0, 5);
    rmse_->setToolTip("RMSE of the total angle error over the plot window [deg]");
    angles_->setToolTip("roll, pitch, yaw [deg]: the estimate solid, the reference dashed");
    timer_.setInterval(50);
    connect(&timer_, &QTimer::timeout, this, &AttitudePlots::redraw);
    timer_.start();
    redraw();
}

namespace {
// An angle that wraps from +180 to -180 would draw a line across the plot: a NaN breaks it.
void addAngle(QCPGraph* g, double t, double deg) {
    if (!g->data()->isEmpty()) {
        const double last = (g->data()->constEnd() - 1)->value;
        if (std::isfinite(last) && std::abs(deg - last) > 180.0) g->addData(t, qQNaN());
    }
    g->addData(t, deg);
}
}  // namespace

void AttitudePlots::append(double t, const Quat& estimate, const std::optional<Quat>& reference) {
    if (paused_) return;
    // Thinned to kPlotPointsPerSecond; a time that goes back (a new stream) is always taken.
    if (t >= last_t_ && t - last_t_ < 1.0 / kPlotPointsPerSecond) return;
    const EulerZyx a = eulerFromQuat(estimate);
    addAngle(angles_->graph(0), t, a.roll_rad * kDeg);
    addAngle(angles_->graph(1), t, a.pitch_rad * kDeg);
    addAngle(angles_->graph(2), t, a.yaw_rad * kDeg);
    if (reference) {
        const EulerZyx r = eulerFromQuat(*reference);
        addAngle(angles_->graph(3), t, r.roll_rad * kDeg);
        addAngle(angles_->graph(4), t, r.pitch_rad * kDeg);
        addAngle(angles_->graph(5), t, r.yaw_rad * kDeg);
        error_->graph(0)->addData(t, orientationError(estimate, *reference).total_rad * kDeg);
    }
    last_t_ = t;
    dirty_ = true;
}

void AttitudePlots::clear() {
    for (int i = 0; i < angles_->graphCount(); ++i) angles_->graph(i)->data()->clear();
    error_->graph(0)->data()->clear();
    dirty_ = true;
}

void AttitudePlots::setWindowSeconds(double s) {
    window_s_ = std::max(1.0, s);
    dirty_ = true;
}

void AttitudePlots::setPaused(bool paused) { paused_ = paused; }

std::optional<double> AttitudePlots::windowRmseDeg() const {
    const auto data = error_->graph(0)->data();
    double sum = 0.0;
    int n = 0;
    for (auto it = data->findBegin(last_t_ - window_s_, false); it != data->constEnd(); ++it) {
        sum += it->value * it->value;
        ++n;
    }
    if (n == 0) return std::nullopt;
    return std::sqrt(sum / n);
}

void AttitudePlots::redraw() {
    if (!dirty_ || paused_ || !std::isfinite(last_t_)) return;
    dirty_ = false;
    // Keep a little more than the window so panning back a bit still has data.
    const double keep = last_t_ - 3.0 * window_s_;
    for (int i = 0; i < angles_->graphCount(); ++i) angles_->graph(i)->data()->removeBefore(keep);
    error_->graph(0)->data()->removeBefore(keep);
    for (QCustomPlot* p : {angles_, error_}) p->xAxis->setRange(last_t_ - window_s_, last_t_);
    const auto rmse = windowRmseDeg();
    if (rmse) {
        double top = 1.0;
        for (auto it = error_->graph(0)->data()->findBegin(last_t_ - window_s_, false);
             it != error_->graph(0)->data()->constEnd(); ++it)
            top = std::max(top, it->value * 1.2);
        error_->yAxis->setRange(0, top);
    }
    rmse_->setText(rmse ? QString("RMSE against the reference over %1 s: %2 deg")
                              .arg(window_s_, 0, 'f', 0)
                              .arg(*rmse, 0, 'f', 2)
                        : QString("no reference attitude in the stream"));
    angles_->replot(QCustomPlot::rpQueuedReplot);
    error_->replot(QCustomPlot::rpQueuedReplot);
}

}  // namespace imuwb::views
