// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// A filter's output over a session as CSV: t_s, valid, q_w..q_z (body to NED), roll_deg,
// pitch_deg, yaw_deg (frames.h), gyro_bias_{x,y,z}_radps. Invalid rows (before
// initialisation or for rejected samples) have valid = 0 and hold the last estimate.

#include <string>
#include <vector>

#include "imuwb/frames.h"

namespace imuwb::io {

struct EstimateRow {
    double t_s = 0.0;
    bool valid = false;
    Quat attitude = Quat::Identity();
    Vec3 gyro_bias_radps = Vec3::Zero();
};

struct EstimateTrace {
    std::string filter;
    std::string source;
    std::vector<EstimateRow> rows;
};

std::string formatEstimateCsv(const EstimateTrace& trace);
void writeEstimateCsv(const EstimateTrace& trace, const std::string& path);

}  // namespace imuwb::io
