// SPDX-License-Identifier: GPL-3.0-or-later
#include "imuwb/views/thermal_plot.h"

#include <qcustomplot.h>
#include <QVBoxLayout>
#include <algorithm>

#include "imuwb/views/plot_style.h"

namespace imuwb::views {

ThermalPlot::ThermalPlot(QWidget* parent) : QWidget(parent), plot_(new QCustomPlot(this)) {
    auto* layout = new QVBoxLayout(this);
    layout->setContentsMargins(0, 0, 0, 0);
    layout->addWidget(plot_);
    stylePlot(plot_, "gyro bias [°/s]");
    plot_->xAxis->setLabel("temperature [°C]");
    const char* names[3] = {"x", "y", "z"};
    for (int i = 0; i < 3; ++i) {
        QCPGraph* g = plot_->addGraph();
        g->setName(QString("%1: per 0.5 K, fitted").arg(names[i]));
        g->setLineStyle(QCPGraph::lsNone);
        g->setScatterStyle(QCPScatterStyle(QCPScatterStyle::ssCircle, axisColour(i), 5));
    }
    for (int i = 0; i < 3; ++i) {
        QCPGraph* g = plot_->addGraph();
        g->setPen(QPen(axisColour(i), 1.5));
        g->removeFromLegend();  // one entry per axis: the dots and the line share its colour
    }
    plot_->legend->setVisible(true);
    plot_->axisRect()->insetLayout()->setInsetAlignment(0, Qt::AlignTop | Qt::AlignLeft);
    plot_->setToolTip(
        "each gyro axis's mean rate per 0.5 K of temperature while the board is still (dots), "
        "and the polynomial fitted to them over the calibrated range (lines)");
}

void ThermalPlot::clear() {
    for (int i = 0; i < plot_->graphCount(); ++i) plot_->graph(i)->data()->clear();
    plot_->replot(QCustomPlot::rpQueuedReplot);
}

int ThermalPlot::binCount() const {
    int n = 0;
    for (int i = 0; i < 3; ++i) n += plot_->graph(i)->dataCount();
    return n;
}

int ThermalPlot::curvePointCount() const {
    int n = 0;
    for (int i = 3; i < 6; ++i) n += plot_->graph(i)->dataCount();
    return n;
}

void ThermalPlot::setData(const std::vector<wizard::TemperatureStep::Bin>& bins,
                          const std::optional<calib::ThermalCalibration>& fit) {
    clear();
    if (bins.empty()) return;
    for (const auto& b : bins)
        for (int i = 0; i < 3; ++i)
            plot_->graph(i)->addData(b.temp_C, b.mean_gyro_radps(i) / kRadPerDeg);
    if (fit && fit->has_gyro && fit->max_C > fit->min_C)
        for (int k = 0; k <= 80; ++k) {
            const double t = fit->min_C + (fit->max_C - fit->min_C) * k / 80.0;
            const Vec3 b = fit->gyroBias(t) / kRadPerDeg;
            for (int i = 0; i < 3; ++i) plot_->graph(3 + i)->addData(t, b(i));
        }
    plot_->rescaleAxes();
    // A margin, and at least 0.02 deg/s of range: a flat curve is not a zoomed-in noise band.
    const QCPRange y = plot_->yAxis->range();
    const double half = std::max(0.01, 0.6 * y.size());
    plot_->yAxis->setRange(y.center() - half, y.center() + half);
    const QCPRange x = plot_->xAxis->range();
    plot_->xAxis->setRange(x.lower - 0.5, x.upper + 0.5);
    plot_->replot(QCustomPlot::rpQueuedReplot);
}

}  // namespace imuwb::views
