// SPDX-License-Identifier: GPL-3.0-or-later
#include "imuwb/views/plot_style.h"

#include <qcustomplot.h>
#include <QLabel>
#include <cmath>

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
