// SPDX-License-Identifier: GPL-3.0-or-later
#include "imuwb/views/plot_style.h"

#include <qcustomplot.h>
#include <QBuffer>
#include <QLabel>
#include <QMenu>
#include <QPixmap>
#include <QSvgGenerator>
#include <cmath>
#include <string>

#include "imuwb/io/atomic_file.h"

namespace imuwb::views {

QColor axisColour(int axis) {
    static const QColor colours[3] = {QColor(230, 90, 80), QColor(90, 190, 100),
                                      QColor(90, 140, 230)};
    return colours[std::clamp(axis, 0, 2)];
}

void addCursorReadout(QCustomPlot* plot, QLabel* readout) {
    // The crosshair: a vertical line at the time under the mouse (the readout's values are
    // the graphs' points there), drawn in the overlay layer so that moving it replots only
    // that layer.
    if (!plot->layer("cursor")) {
        plot->addLayer("cursor", nullptr, QCustomPlot::limAbove);
        plot->layer("cursor")->setMode(QCPLayer::lmBuffered);
    }
    auto* line = new QCPItemStraightLine(plot);
    line->setLayer("cursor");
    line->setPen(QPen(QColor(220, 220, 230, 150), 1, Qt::DashLine));
    line->setSelectable(false);
    line->setVisible(false);
    line->setObjectName("crosshair");
    QObject::connect(plot, &QCustomPlot::mouseMove, readout, [plot, readout, line](QMouseEvent* e) {
        const double t = plot->xAxis->pixelToCoord(e->pos().x());
        line->point1->setCoords(t, 0.0);
        line->point2->setCoords(t, 1.0);
        line->setVisible(plot->axisRect()->rect().contains(e->pos()));
        line->layer()->replot();
        QString text = QString("cursor t = %1 s (%2)").arg(t, 0, 'f', 3).arg(plot->yAxis->label());
        for (int i = 0; i < plot->graphCount(); ++i) {
            QCPGraph* g = plot->graph(i);
            if (!g->visible() || g->data()->isEmpty()) continue;
            const auto it = g->data()->findBegin(t, false);
            if (it == g->data()->constEnd() || !std::isfinite(it->value)) continue;
            text += QString("  %1 %2").arg(g->name()).arg(it->value, 0, 'f', 2);
        }
        readout->setText(text);
    });
}

namespace {
constexpr const char* kYFixed = "imuwb_y_range_fixed";
}

bool yRangeFixed(const QCustomPlot* plot) { return plot->property(kYFixed).toBool(); }

void setYRangeFixed(QCustomPlot* plot, bool fixed) { plot->setProperty(kYFixed, fixed); }

void addYRangeMenu(QCustomPlot* plot) {
    setYRangeFixed(plot, false);
    plot->setContextMenuPolicy(Qt::CustomContextMenu);
    QObject::connect(plot, &QWidget::customContextMenuRequested, plot, [plot](const QPoint& at) {
        QMenu menu(plot);
        QAction* fix = menu.addAction("Fix the y range here");
        fix->setToolTip("keep the range shown now; zoom and drag it with the mouse");
        QAction* follow = menu.addAction("Autoscale y");
        fix->setCheckable(true);
        follow->setCheckable(true);
        fix->setChecked(yRangeFixed(plot));
        follow->setChecked(!yRangeFixed(plot));
        QAction* chosen = menu.exec(plot->mapToGlobal(at));
        if (chosen) setYRangeFixed(plot, chosen == fix);
        plot->replot();
    });
}

void autoscaleY(QCustomPlot* p, double pad_fraction, double pad_min) {
    if (yRangeFixed(p)) return;
    bool any = false;
    QCPRange all;
    for (int i = 0; i < p->graphCount(); ++i) {
        if (!p->graph(i)->visible()) continue;
        bool found = false;
        const QCPRange r = p->graph(i)->getValueRange(found, QCP::sdBoth, p->xAxis->range());
        if (!found) continue;
        all = any ? QCPRange(std::min(all.lower, r.lower), std::max(all.upper, r.upper)) : r;
        any = true;
    }
    if (any)
        p->yAxis->setRange(all.lower - pad_fraction * all.size() - pad_min,
                           all.upper + pad_fraction * all.size() + pad_min);
}

void legendAbovePlot(QCustomPlot* plot) {
    QCPLegend* legend = plot->legend;
    if (plot->plotLayout()->rowCount() < 2) {
        plot->plotLayout()->insertRow(0);
        plot->plotLayout()->addElement(0, 0, legend);  // takes it out of the axis rect's inset
        plot->plotLayout()->setRowStretchFactor(0, 0.001);
        plot->plotLayout()->setRowSpacing(0);
    }
    legend->setWrap(0);
    legend->setFillOrder(QCPLayoutGrid::foColumnsFirst, true);  // one row, the entries across
    legend->setBrush(Qt::NoBrush);
    legend->setBorderPen(Qt::NoPen);
    legend->setMargins(QMargins(4, 0, 4, 0));
    legend->setRowSpacing(0);
    legend->setColumnSpacing(12);
    legend->setVisible(true);
}

void alignLeftMargins(std::initializer_list<QCustomPlot*> plots) {
    int left = 0;
    for (QCustomPlot* p : plots) {
        const QFontMetrics ticks(p->yAxis->tickLabelFont()), title(p->yAxis->labelFont());
        left = std::max(left, ticks.horizontalAdvance("-88888.8") + title.height() +
                                  p->yAxis->labelPadding() + p->yAxis->tickLabelPadding() + 8);
    }
    for (QCustomPlot* p : plots) {
        p->axisRect()->setAutoMargins(QCP::msTop | QCP::msRight | QCP::msBottom);
        p->axisRect()->setMargins(QMargins(left, 0, 0, 0));
    }
}

void fitTickCount(QCustomPlot* plot) {
    const int line = QFontMetrics(plot->yAxis->tickLabelFont()).height();
    plot->yAxis->ticker()->setTickCount(std::clamp(plot->axisRect()->height() / (3 * line), 2, 8));
}

double continuedTime(double t_s, double last_plot_t_s, double& offset_s, bool& new_stream) {
    new_stream = std::isfinite(last_plot_t_s) && t_s + offset_s < last_plot_t_s;
    if (new_stream) offset_s = last_plot_t_s + kStreamGap_s - t_s;
    return t_s + offset_s;
}

std::pair<double, double> timeWindow(double first_t_s, double last_t_s, double window_s) {
    if (last_t_s - window_s >= first_t_s) return {last_t_s - window_s, last_t_s};
    return {first_t_s, first_t_s + window_s};
}

namespace {
// The plots one under the other, as vectors: each drawn by QCustomPlot's own painter in its
// vector mode (as its savePdf does), into an SVG of their widths and summed heights.
QByteArray plotsAsSvg(std::initializer_list<QCustomPlot*> plots) {
    int width = 0, height = 0;
    for (const QCustomPlot* p : plots) {
        width = std::max(width, p->width());
        height += p->height();
    }
    QByteArray svg;
    QBuffer buffer(&svg);
    buffer.open(QIODevice::WriteOnly);
    QSvgGenerator generator;
    generator.setOutputDevice(&buffer);
    generator.setSize(QSize(width, height));
    generator.setViewBox(QRect(0, 0, width, height));
    generator.setTitle("IMU Workbench plots");
    QCPPainter painter;
    if (!painter.begin(&generator)) return {};
    painter.setMode(QCPPainter::pmVectorized);
    painter.setMode(QCPPainter::pmNoCaching);
    int top = 0;
    for (QCustomPlot* p : plots) {
        painter.save();
        painter.translate(0, top);
        p->toPainter(&painter, p->width(), p->height());
        painter.restore();
        top += p->height();
    }
    painter.end();
    return svg;
}
}  // namespace

QString exportPlots(QWidget* shown, std::initializer_list<QCustomPlot*> plots,
                    const QString& base) {
    std::string csv = "plot,graph,t_s,value\n";
    for (const QCustomPlot* p : plots) {
        const QString plot = p->yAxis->label();
        const QCPRange window = p->xAxis->range();
        for (int i = 0; i < p->graphCount(); ++i) {
            const QCPGraph* g = p->graph(i);
            if (!g->visible() || g->data()->isEmpty()) continue;
            for (auto it = g->data()->findBegin(window.lower, false);
                 it != g->data()->constEnd() && it->key <= window.upper; ++it) {
                if (!std::isfinite(it->value)) continue;
                csv += QString("\"%1\",\"%2\",%3,%4\n")
                           .arg(plot, g->name())
                           .arg(it->key, 0, 'g', 12)
                           .arg(it->value, 0, 'g', 9)
                           .toStdString();
            }
        }
    }
    try {
        const QPixmap picture = shown->grab();
        QByteArray png;
        QBuffer buffer(&png);
        if (!buffer.open(QIODevice::WriteOnly) || !picture.save(&buffer, "PNG"))
            return "the picture could not be encoded as PNG";
        const QByteArray svg = plotsAsSvg(plots);
        if (svg.isEmpty()) return "the plots could not be drawn as SVG";
        imuwb::io::writeFileAtomically((base + ".png").toStdString(),
                                       std::string_view(png.constData(), png.size()));
        imuwb::io::writeFileAtomically((base + ".svg").toStdString(),
                                       std::string_view(svg.constData(), svg.size()));
        imuwb::io::writeFileAtomically((base + ".csv").toStdString(), csv);
    } catch (const std::exception& e) {
        return QString::fromStdString(e.what());
    }
    return {};
}

int redrawIntervalMs(std::initializer_list<const QCustomPlot*> plots) {
    double replot_ms = 0.0;
    for (const QCustomPlot* p : plots) replot_ms += p->replotTime(true);
    return static_cast<int>(std::clamp(3.0 * replot_ms, 50.0, 250.0));
}

void stylePlot(QCustomPlot* p, const QString& y_label) {
    p->setBackground(QColor(34, 38, 46));
    for (QCPAxis* a : {p->xAxis, p->yAxis}) {
        a->setBasePen(QPen(Qt::lightGray));
        a->setTickPen(QPen(Qt::lightGray));
        a->setSubTickPen(QPen(Qt::gray));
        a->setTickLabelColor(Qt::lightGray);
        a->setLabelColor(Qt::lightGray);
        a->grid()->setPen(QPen(QColor(70, 75, 85), 1, Qt::DotLine));
        // QCustomPlot's default zero line is near-white and solid: it read as a trace (the
        // legend's white "estimate" style).
        a->grid()->setZeroLinePen(QPen(QColor(95, 100, 112), 1, Qt::DashDotLine));
    }
    p->xAxis->setLabel("time [s]");
    p->yAxis->setLabel(y_label);
    p->setInteractions(QCP::iRangeDrag | QCP::iRangeZoom);
    // Software GL and a 2-core machine: antialiased polylines cost more than the rest together.
    p->setNotAntialiasedElements(QCP::aeAll);
    p->setPlottingHint(QCP::phFastPolylines, true);
    p->legend->setBrush(QColor(34, 38, 46, 200));
    p->legend->setTextColor(Qt::lightGray);
    p->legend->setBorderPen(QPen(Qt::gray));
}

}  // namespace imuwb::views
