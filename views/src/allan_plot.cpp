// SPDX-License-Identifier: GPL-3.0-or-later
#include "imuwb/views/allan_plot.h"

#include <qcustomplot.h>
#include <QVBoxLayout>
#include <cmath>

#include "imuwb/views/plot_style.h"

namespace imuwb::views {

AllanPlot::AllanPlot(QWidget* parent) : QWidget(parent), plot_(new QCustomPlot(this)) {
    auto* layout = new QVBoxLayout(this);
    layout->setContentsMargins(0, 0, 0, 0);
    layout->addWidget(plot_);
    stylePlot(plot_, "Allan deviation [rad/s]");
    plot_->xAxis->setLabel("averaging time tau [s]");
    for (QCPAxis* a : {plot_->xAxis, plot_->yAxis}) {
        a->setScaleType(QCPAxis::stLogarithmic);
        a->setTicker(QSharedPointer<QCPAxisTickerLog>(new QCPAxisTickerLog));
        a->setNumberFormat("eb");
        a->setNumberPrecision(0);
    }
    const char* names[3] = {"x", "y", "z"};
    for (int i = 0; i < 3; ++i) {
        QCPGraph* g = plot_->addGraph();
        g->setName(QString("%1 measured").arg(names[i]));
        g->setLineStyle(QCPGraph::lsNone);
        g->setScatterStyle(QCPScatterStyle(QCPScatterStyle::ssCircle, axisColour(i), 5));
    }
    for (int i = 0; i < 3; ++i) {
        QCPGraph* g = plot_->addGraph();
        g->setName(QString("%1 model").arg(names[i]));
        g->setPen(QPen(axisColour(i), 1.5));
    }
    plot_->legend->setVisible(true);
    plot_->setToolTip(
        "overlapping Allan deviation of each gyro axis (dots) and the fitted noise model "
        "(white noise, bias instability, rate random walk, Gauss-Markov bias)");
}

void AllanPlot::clear() {
    for (int i = 0; i < plot_->graphCount(); ++i) plot_->graph(i)->data()->clear();
    plot_->replot(QCustomPlot::rpQueuedReplot);
}

int AllanPlot::pointCount() const {
    int n = 0;
    for (int i = 0; i < 3; ++i) n += plot_->graph(i)->dataCount();
    return n;
}

void AllanPlot::setData(const std::array<std::vector<calib::AllanPoint>, 3>& points,
                        const std::optional<std::array<calib::GyroNoiseModel, 3>>& models) {
    clear();
    double lo = 1e300, hi = 0.0, ylo = 1e300, yhi = 0.0;
    for (int i = 0; i < 3; ++i)
        for (const calib::AllanPoint& p : points[static_cast<std::size_t>(i)]) {
            if (!(p.adev > 0.0)) continue;
            plot_->graph(i)->addData(p.tau_s, p.adev);
            lo = std::min(lo, p.tau_s);
            hi = std::max(hi, p.tau_s);
            ylo = std::min(ylo, p.adev);
            yhi = std::max(yhi, p.adev);
        }
    if (hi <= lo) return;
    if (models)
        for (int i = 0; i < 3; ++i)
            for (int k = 0; k <= 60; ++k) {
                const double tau = lo * std::pow(hi / lo, k / 60.0);
                const double adev = std::sqrt(
                    calib::gyroNoiseAllanVariance((*models)[static_cast<std::size_t>(i)], tau));
                plot_->graph(3 + i)->addData(tau, adev);
            }
    plot_->xAxis->setRange(lo / 1.5, hi * 1.5);
    plot_->yAxis->setRange(ylo / 2.0, yhi * 2.0);
    plot_->replot(QCustomPlot::rpQueuedReplot);
}

}  // namespace imuwb::views
