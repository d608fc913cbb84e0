// SPDX-License-Identifier: GPL-3.0-or-later
#include "imuwb/views/plot_style.h"

#include <qcustomplot.h>
#include <QBuffer>
#include <QLabel>
#include <QPixmap>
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
    QObject::connect(plot, &QCustomPlot::mouseMove, readout, [plot, readout](QMouseEvent* e) {
        const double t = plot->xAxis->pixelToCoord(e->pos().x());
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

std::pair<double, double> timeWindow(double first_t_s, double last_t_s, double window_s) {
    if (last_t_s - window_s >= first_t_s) return {last_t_s - window_s, last_t_s};
    return {first_t_s, first_t_s + window_s};
}

QString exportPlots(QWidget* shown, std::initializer_list<const QCustomPlot*> plots,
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
        imuwb::io::writeFileAtomically((base + ".png").toStdString(),
                                       std::string_view(png.constData(), png.size()));
        imuwb::io::writeFileAtomically((base + ".csv").toStdString(), csv);
    } catch (const std::exception& e) {
        return QString::fromStdString(e.what());
    }
    return {};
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
