// SPDX-License-Identifier: GPL-3.0-or-later
#include "imuwb/io/estimate_csv.h"

#include <cstdio>
#include <numbers>

#include "imuwb/io/atomic_file.h"

namespace imuwb::io {

std::string formatEstimateCsv(const EstimateTrace& trace) {
    constexpr double deg = 180.0 / std::numbers::pi;
    std::string out = "# filter: " + trace.filter + "\n# source: " + trace.source +
                      "\n# frame: earth NED, Hamilton quaternion body to earth, Euler Z-Y-X\n"
                      "t_s,valid,q_w,q_x,q_y,q_z,roll_deg,pitch_deg,yaw_deg,"
                      "gyro_bias_x_radps,gyro_bias_y_radps,gyro_bias_z_radps\n";
    char buf[384];
    for (const EstimateRow& r : trace.rows) {
        const EulerZyx e = eulerFromQuat(r.attitude);
        std::snprintf(buf, sizeof buf,
                      "%.9g,%d,%.9f,%.9f,%.9f,%.9f,%.5f,%.5f,%.5f,%.6e,%.6e,%.6e\n", r.t_s,
                      r.valid ? 1 : 0, r.attitude.w(), r.attitude.x(), r.attitude.y(),
                      r.attitude.z(), e.roll_rad * deg, e.pitch_rad * deg, e.yaw_rad * deg,
                      r.gyro_bias_radps.x(), r.gyro_bias_radps.y(), r.gyro_bias_radps.z());
        out += buf;
    }
    return out;
}

void writeEstimateCsv(const EstimateTrace& trace, const std::string& path) {
    writeFileAtomically(path, formatEstimateCsv(trace));
}

}  // namespace imuwb::io
