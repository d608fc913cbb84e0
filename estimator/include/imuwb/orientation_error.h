// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Orientation error as the BROAD benchmark defines it (Laidig et al., Data 6(7), 2021):
//   e = q_est (x) conj(q_true), both body-to-earth in the same earth frame, normalised;
//   total = 2 acos(|e_w|), heading = 2 atan(|e_z / e_w|), inclination = 2 acos(sqrt(e_w^2 +
//   e_z^2)).
// The heading and inclination parts are the same for an NED or an ENU earth frame (the frame
// change maps the vertical axis to itself), so errors are computed in NED (frames.h).

#include <vector>

#include "imuwb/frames.h"

namespace imuwb {

struct OrientationError {
    double total_rad = 0.0;
    double heading_rad = 0.0;
    double inclination_rad = 0.0;
};

OrientationError orientationError(const Quat& estimate, const Quat& truth);

// Root mean square, percentile (linear interpolation between order statistics) and maximum
// of a list of values; all 0 for an empty list.
double rootMeanSquare(const std::vector<double>& values);
double percentile(std::vector<double> values, double fraction);

}  // namespace imuwb
