// SPDX-License-Identifier: GPL-3.0-or-later
#include "imuwb/views/plot_style.h"

#include <qcustomplot.h>

namespace imuwb::views {

QColor axisColour(int axis) {
    static const QColor colours[3] = {QColor(230, 90, 80), QColor(90, 190, 100),
                                      QColor(90, 140, 230)};
    return colours[std::clamp(axis, 0, 2)];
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
