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
// The angle plot's graphs: 0-2 the estimate, 3-5 the reference, 6-8 the comparison (roll,
// pitch, yaw); then the legend-only ones: 9-11 the colours, and the line styles.
constexpr int kLegendMain = 12, kLegendReference = 13, kLegendComparison = 14;
}  // namespace

AttitudePlots::AttitudePlots(QWidget* parent)
    : QWidget(parent),
      angles_(new QCustomPlot(this)),
      error_(new QCustomPlot(this)),
      rmse_(new QLabel(this)),
      cursor_(new QLabel(this)) {
    auto* layout = new QVBoxLayout(this);
    layout->setContentsMargins(0, 0, 0, 0);
    layout->addWidget(angles_, 3);
    layout->addWidget(error_, 2);
    layout->addWidget(rmse_);
    layout->addWidget(cursor_);
    cursor_->setText("move the mouse over a plot for its values");
    addCursorReadout(angles_, cursor_);
    addCursorReadout(error_, cursor_);
    addYRangeMenu(angles_);
    addYRangeMenu(error_);
    stylePlot(angles_, "angle [°]");
    stylePlot(error_, "error [°]");
    // Tall enough for the tick labels and the y title at any window size (60-90 px each at
    // 1200 x 800 overlapped the labels and cut the titles).
    angles_->setMinimumHeight(150);
    error_->setMinimumHeight(110);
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
    for (int i = 0; i < 3; ++i) {
        QCPGraph* g = angles_->addGraph();
        g->setPen(QPen(axisColour(i).lighter(130), 1.2, Qt::DotLine));
    }
    // The legend says what a colour and what a line style mean, not every trace: nine entries
    // ("roll robust", ... "yaw paper") did not fit one row. Legend-only graphs hold no data.
    for (int i = 0; i < angles_->graphCount(); ++i) angles_->graph(i)->removeFromLegend();
    for (int i = 0; i < 3; ++i) {
        QCPGraph* g = angles_->addGraph();
        g->setName(names[i]);
        g->setPen(QPen(axisColour(i), 2.0));
    }
    for (const Qt::PenStyle style : {Qt::SolidLine, Qt::DashLine, Qt::DotLine}) {
        QCPGraph* g = angles_->addGraph();
        g->setPen(QPen(Qt::lightGray, 1.5, style));
    }
    angles_->graph(kLegendReference)->setName("reference");
    QFont small = angles_->legend->font();
    small.setPointSizeF(small.pointSizeF() * 0.8);
    angles_->legend->setFont(small);
    error_->legend->setFont(small);
    legendAbovePlot(angles_);
    legendAbovePlot(error_);
    alignLeftMargins({angles_, error_});
    angles_->xAxis->setLabel("");  // one time title, under the error plot
    // Adaptive sampling draws each pixel column from its minimum to its maximum, across the
    // NaN that breaks a wrap from +180 to -180 (addAngle): a roll near 180 deg became a row of
    // vertical lines.
    for (int i = 0; i < angles_->graphCount(); ++i) angles_->graph(i)->setAdaptiveSampling(false);
    angles_->yAxis->setRange(-180, 180);
    QCPGraph* e = error_->addGraph();
    e->setName("total angle error");
    e->setPen(QPen(QColor(240, 200, 80), 1.5));
    QCPGraph* e2 = error_->addGraph();
    e2->setPen(QPen(QColor(200, 140, 240), 1.2, Qt::DotLine));
    error_->yAxis->setRange(0, 5);
    rmse_->setToolTip("RMSE of the total angle error over the plot window [deg]");
    angles_->setToolTip("roll, pitch, yaw [deg]: the estimate solid, the reference dashed");
    setFilterNames("estimate", "");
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

void AttitudePlots::setFilterNames(const QString& main, const QString& comparison) {
    main_name_ = main;
    comparison_name_ = comparison;
    const char* names[3] = {"roll", "pitch", "yaw"};
    for (int i = 0; i < 3; ++i) {
        angles_->graph(i)->setName(QString("%1 %2").arg(names[i], main));
        angles_->graph(3 + i)->setName(QString("%1 reference").arg(names[i]));
        angles_->graph(6 + i)->setName(QString("%1 %2").arg(names[i], comparison));
        angles_->graph(6 + i)->setVisible(!comparison.isEmpty());
    }
    angles_->graph(kLegendMain)->setName(main);
    angles_->graph(kLegendComparison)->setName(comparison);
    if (comparison.isEmpty())
        angles_->graph(kLegendComparison)->removeFromLegend();
    else
        angles_->graph(kLegendComparison)->addToLegend();
    error_->graph(0)->setName("error " + main);
    error_->graph(1)->setName("error " + comparison);
    error_->graph(1)->setVisible(!comparison.isEmpty());
    if (comparison.isEmpty())
        error_->graph(1)->removeFromLegend();
    else
        error_->graph(1)->addToLegend();
    dirty_ = true;
}

int AttitudePlots::estimatePoints() const { return angles_->graph(0)->dataCount(); }
int AttitudePlots::referencePoints() const { return angles_->graph(3)->dataCount(); }

void AttitudePlots::append(double stream_t, const Quat& estimate,
                           const std::optional<Quat>& reference,
                           const std::optional<Quat>& comparison) {
    if (paused_) return;
    bool new_stream = false;
    const double t = continuedTime(stream_t, last_t_, offset_s_, new_stream);
    if (new_stream) {
        const double gap = last_t_ + 0.5 * kStreamGap_s;
        for (QCustomPlot* p : {angles_, error_})
            for (int i = 0; i < p->graphCount(); ++i) p->graph(i)->addData(gap, qQNaN());
    } else if (t - last_t_ < 1.0 / kPlotPointsPerSecond) {
        return;  // thinned to kPlotPointsPerSecond
    }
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
        if (comparison)
            error_->graph(1)->addData(t,
                                      orientationError(*comparison, *reference).total_rad * kDeg);
    }
    if (comparison) {
        const EulerZyx c = eulerFromQuat(*comparison);
        addAngle(angles_->graph(6), t, c.roll_rad * kDeg);
        addAngle(angles_->graph(7), t, c.pitch_rad * kDeg);
        addAngle(angles_->graph(8), t, c.yaw_rad * kDeg);
    }
    if (!std::isfinite(first_t_)) first_t_ = t;
    last_t_ = t;
    dirty_ = true;
}

QString AttitudePlots::exportWindow(const QString& base) {
    return exportPlots(this, {angles_, error_}, base);
}

void AttitudePlots::setAngleRangeFixed(bool fixed) {
    angle_range_fixed_ = fixed;
    dirty_ = true;
}

void AttitudePlots::clear() {
    for (int i = 0; i < angles_->graphCount(); ++i) angles_->graph(i)->data()->clear();
    for (int i = 0; i < error_->graphCount(); ++i) error_->graph(i)->data()->clear();
    last_t_ = first_t_ = -std::numeric_limits<double>::infinity();
    offset_s_ = 0.0;
    dirty_ = true;
}

void AttitudePlots::setWindowSeconds(double s) {
    window_s_ = std::max(1.0, s);
    dirty_ = true;
}

void AttitudePlots::setPaused(bool paused) { paused_ = paused; }

std::optional<double> AttitudePlots::windowRmseDeg(int filter) const {
    const auto data = error_->graph(filter)->data();
    double sum = 0.0;
    int n = 0;
    for (auto it = data->findBegin(last_t_ - window_s_, false); it != data->constEnd(); ++it) {
        if (!std::isfinite(it->value)) continue;  // the break between two streams
        sum += it->value * it->value;
        ++n;
    }
    if (n == 0) return std::nullopt;
    return std::sqrt(sum / n);
}

std::optional<double> AttitudePlots::windowRmseSpanSeconds() const {
    const auto data = error_->graph(0)->data();
    for (auto it = data->findBegin(last_t_ - window_s_, false); it != data->constEnd(); ++it)
        if (std::isfinite(it->value) && it->key >= last_t_ - window_s_)
            return std::min(window_s_, last_t_ - it->key);
    return std::nullopt;
}

QString AttitudePlots::rmseText() const { return rmse_->text(); }

void AttitudePlots::redraw() {
    if (!dirty_ || paused_ || !std::isfinite(last_t_)) return;
    dirty_ = false;
    // Keep a little more than the window so panning back a bit still has data.
    const double keep = last_t_ - 3.0 * window_s_;
    for (int i = 0; i < angles_->graphCount(); ++i) angles_->graph(i)->data()->removeBefore(keep);
    for (int i = 0; i < error_->graphCount(); ++i) error_->graph(i)->data()->removeBefore(keep);
    const auto [from, to] = timeWindow(first_t_, last_t_, window_s_);
    for (QCustomPlot* p : {angles_, error_}) p->xAxis->setRange(from, to);
    if (yRangeFixed(angles_)) {
        // the user's range (plot_style.h)
    } else if (angle_range_fixed_) {
        angles_->yAxis->setRange(-180, 180);
    } else {
        // Zoomed to the angles in the window (a level flight is not a flat line at +-180
        // scale), at least 10 deg tall, never beyond the +-180 the angles wrap at.
        bool any = false;
        double lo = 0.0, hi = 0.0;
        for (int i = 0; i < angles_->graphCount(); ++i) {
            if (!angles_->graph(i)->visible()) continue;
            bool found = false;
            const QCPRange r =
                angles_->graph(i)->getValueRange(found, QCP::sdBoth, QCPRange(from, to));
            if (!found) continue;
            lo = any ? std::min(lo, r.lower) : r.lower;
            hi = any ? std::max(hi, r.upper) : r.upper;
            any = true;
        }
        if (any) {
            const double pad = std::max(5.0 - 0.5 * (hi - lo), 0.08 * (hi - lo));
            angles_->yAxis->setRange(std::max(-185.0, lo - pad), std::min(185.0, hi + pad));
        }
    }
    const auto rmse = windowRmseDeg();
    if (rmse && !yRangeFixed(error_)) {
        double top = 1.0;
        for (int i = 0; i < error_->graphCount(); ++i)
            for (auto it = error_->graph(i)->data()->findBegin(last_t_ - window_s_, false);
                 it != error_->graph(i)->data()->constEnd(); ++it)
                top = std::max(top, it->value * 1.2);
        error_->yAxis->setRange(0, top);
    }
    // The seconds it covers, not the window's: a 2 s file was said to be scored over 20 s.
    const double span = windowRmseSpanSeconds().value_or(window_s_);
    QString text = rmse ? QString("RMSE against the reference over %1 s: %2 %3 deg")
                              .arg(span, 0, 'f', span < 9.95 ? 1 : 0)
                              .arg(main_name_)
                              .arg(*rmse, 0, 'f', 2)
                        : QString("no reference attitude in the stream");
    if (const auto second = windowRmseDeg(1); rmse && second && !comparison_name_.isEmpty())
        text += QString(", %1 %2 deg").arg(comparison_name_).arg(*second, 0, 'f', 2);
    rmse_->setText(text);
    fitTickCount(angles_);
    fitTickCount(error_);
    angles_->replot(QCustomPlot::rpQueuedReplot);
    error_->replot(QCustomPlot::rpQueuedReplot);
    timer_.setInterval(redrawIntervalMs({angles_, error_}));
}

}  // namespace imuwb::views
