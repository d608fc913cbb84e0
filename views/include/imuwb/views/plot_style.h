// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// The look shared by the workbench's time plots (dark, axis labels with units, drag and zoom).

#include <QColor>
#include <QString>
#include <initializer_list>
#include <utility>

class QCustomPlot;
class QLabel;
class QWidget;

namespace imuwb::views {

void stylePlot(QCustomPlot* plot, const QString& y_label);
// Plots keep at most this many points per second and graph: a 1 kHz stream would otherwise
// redraw 120 000 points 20 times a second.
inline constexpr double kPlotPointsPerSecond = 250.0;

// While the mouse is over `plot`: the time under it and each shown graph's value there (its
// first point at or after that time) in `readout`, with the y axis's label for the unit.
void addCursorReadout(QCustomPlot* plot, QLabel* readout);

// The y axis follows the data shown (autoscale) until the user fixes it. A right click on the
// plot offers "Fix the y range here" (the range now shown stays; zoom and drag it with the
// mouse) and "Autoscale y". The plots' redraw asks yRangeFixed() before rescaling.
void addYRangeMenu(QCustomPlot* plot);
bool yRangeFixed(const QCustomPlot* plot);
void setYRangeFixed(QCustomPlot* plot, bool fixed);
// Sets the y range to the visible graphs' values in the x range shown, widened by `pad_fraction`
// of their span and by `pad_min` each way; unchanged when no graph has a point there or the
// range is fixed.
void autoscaleY(QCustomPlot* plot, double pad_fraction, double pad_min);

// The legend in a row of its own above the axis rect, its entries across: it never covers the
// data (inside the axis rect it hid the newest samples and the acc plot's z).
void legendAbovePlot(QCustomPlot* plot);
// Stacked plots' time axes line up: every axis rect gets the same left margin, wide enough for
// the widest tick label and the y title in the plots' own font.
void alignLeftMargins(std::initializer_list<QCustomPlot*> plots);
// The y axis's ticks spaced by the tick labels' font: at most one label per three text lines
// of the axis rect's height (the default five overlapped on a short plot).
void fitTickCount(QCustomPlot* plot);
// The plots keep their history until cleared: a new stream whose time starts again (a
// reconnect, session time 0) goes on after the old data. Given the plots' last time and the
// offset so far, the plot time of stream time `t_s`; on a new stream `offset_s` becomes the
// shift that puts it `kStreamGap_s` after the old data, and `new_stream` says so (the caller
// breaks its lines there).
inline constexpr double kStreamGap_s = 1.0;
double continuedTime(double t_s, double last_plot_t_s, double& offset_s, bool& new_stream);

// The shown time window: the last `window_s` up to `last_t_s`, but not before the data's first
// time (a file starting at 0 shows 0 to the window, not 15 s of empty negative time).
std::pair<double, double> timeWindow(double first_t_s, double last_t_s, double window_s);

// What the plots show, for a user to keep: `base`.png (the widget as drawn), `base`.svg (the
// plots stacked as vectors, for a paper) and `base`.csv (every visible graph's points in the
// shown time window: plot,graph,t_s,value, one line per point; the NaN that breaks a wrapped
// angle is left out). Each written atomically; "" on success, else the reason.
QString exportPlots(QWidget* shown, std::initializer_list<QCustomPlot*> plots, const QString& base);

// How often live plots redraw [ms]: 20 Hz while their replots are cheap, slower when they are
// not, so that replotting takes at most a third of the GUI thread (QCustomPlot's averaged
// replotTime). At 1920 x 1080 on llvmpipe a replot of the attitude plots takes ~40 ms: at a
// fixed 20 Hz they held the GUI thread 86 % of the time and the 3-D view fell to 10 fps.
int redrawIntervalMs(std::initializer_list<const QCustomPlot*> plots);

// The x, y, z (or roll, pitch, yaw) colours.
QColor axisColour(int axis);

}  // namespace imuwb::views
