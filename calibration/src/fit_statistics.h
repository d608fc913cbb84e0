// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Shared by the fits: what a solved Ceres problem says about the quality of its parameters.

#include <Eigen/Core>
#include <optional>
#include <vector>

namespace ceres {
class Problem;
}

namespace imuwb::calib {

// The middle value (the upper one of an even count; nth_element, O(n)); `values` is taken by
// copy. Not for an empty vector.
double median(std::vector<double> values);

// The condition number of J^T J at the current parameters, with the columns of J scaled to unit
// norm first (Jacobi scaling) so that the figure speaks of the geometry of the data, not of the
// parameters' units. Free parameters only.
double scaledConditionNumber(ceres::Problem& problem);

// The joint covariance of `blocks` (in order, each block's full size), from ceres::Covariance
// (dense SVD, so a rank-deficient problem still gets an answer), times the residual variance:
// Ceres assumes unit-variance residuals. Empty when Ceres cannot compute it.
std::optional<Eigen::MatrixXd> scaledCovariance(ceres::Problem& problem,
                                                const std::vector<const double*>& blocks,
                                                double residual_variance);

}  // namespace imuwb::calib
