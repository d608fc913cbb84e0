// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Reader for trials of the BROAD dataset (Laidig et al., Data 6(7), 2021; CC BY 4.0):
// MATLAB v5 files with imu_acc [m/s^2], imu_gyr [rad/s], imu_mag [uT] (N x 3, sensor frame),
// opt_quat (N x 4, sensor to ENU, NaN where the cameras lost the markers), movement (N x 1)
// and sampling_rate [Hz]. The session keeps the sensor axes; the ground truth becomes the
// session's truth, converted to NED (frames.h), and `movement` becomes `scored`.

#include <string>

#include "imuwb/imu_sample.h"

namespace imuwb::io {

// Throws std::runtime_error naming the file and the variable that is missing or malformed.
Session readBroadTrial(const std::string& path);

}  // namespace imuwb::io
