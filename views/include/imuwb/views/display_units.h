// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// A unit as the GUI writes it: the plain-ASCII units of the code's tables and names
// (ekf_parameters.h: "m/s^2", "uT", "rad/s/sqrt(Hz)") in the symbols a reader expects
// (m/s², µT, rad/s/√Hz). Only for display: files and the CLI keep the ASCII form.

#include <QString>

namespace imuwb::views {

inline QString displayUnit(QString unit) {
    unit.replace("sqrt(Hz)", "√Hz").replace("sqrt(s)", "√s").replace("^2", "²");
    unit.replace("^3", "³").replace("uT", "µT").replace("deg/s", "°/s");
    return unit;
}

}  // namespace imuwb::views
