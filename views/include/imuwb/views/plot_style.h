// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// The look shared by the workbench's time plots (dark, axis labels with units, drag and zoom).

#include <QColor>
#include <QString>

class QCustomPlot;
class QLabel;

namespace imuwb::views {

void stylePlot(QCustomPlot* plot, const QString& y_label);
// Plots keep at most this many points per second and graph: a 1 kHz stream would otherwise
// redraw 120 000 points 20 times a second.
inline constexpr double kPlotPointsPerSecond = 250.0;

// While the mouse is over `plot`: the time under it and each shown graph's value there (its
// first point at or after that time) in `readout`, with the y axis's label for the unit.
void addCursorReadout(QCustomPlot* plot, QLabel* readout);

// The x, y, z (or roll, pitch, yaw) colours.
QColor axisColour(int axis);

}  // namespace imuwb::views
