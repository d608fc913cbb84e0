// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// The look shared by the workbench's time plots (dark, axis labels with units, drag and zoom).

#include <QColor>
#include <QString>

class QCustomPlot;

namespace imuwb::views {

void stylePlot(QCustomPlot* plot, const QString& y_label);
// The x, y, z (or roll, pitch, yaw) colours.
QColor axisColour(int axis);

}  // namespace imuwb::views
