// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Shared by the fits: the condition number of J^T J at a Ceres problem's current parameters,
// with the columns of J scaled to unit norm first (Jacobi scaling) so that the figure speaks of
// the geometry of the data, not of the parameters' units.

namespace ceres {
class Problem;
}

namespace imuwb::calib {

double scaledConditionNumber(ceres::Problem& problem);

}  // namespace imuwb::calib
