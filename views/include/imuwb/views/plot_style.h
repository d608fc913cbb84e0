// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// The look shared by the workbench's time plots (dark, axis labels with units, drag and zoom).

#include <QColor>
#include <QString>

class QCustomPlot;

namespace imuwb::views {

void stylePlot(QCustomPlot* plot, const QString& y_label);
// Plots keep at most this many points per second and graph: a 1 kHz stream would otherwise
// redraw 120 000 points 20 times a second.
inline constexpr double kPlotPointsPerSecond = 250.0;

// The x, y, z (or roll, pitch, yaw) colours.
QColor axisColour(int axis);

}  // namespace imuwb::views
