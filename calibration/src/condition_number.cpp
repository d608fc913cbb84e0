// SPDX-License-Identifier: GPL-3.0-or-later
#include "condition_number.h"

#include <ceres/ceres.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <vector>

namespace imuwb::calib {

double scaledConditionNumber(ceres::Problem& problem) {
    // Only the free parameters: a block held constant (the 6-parameter accelerometer model's
    // misalignment) has an all-zero column that would make every condition number infinite.
    ceres::Problem::EvaluateOptions options;
    std::vector<double*> blocks;
    problem.GetParameterBlocks(&blocks);
    for (double* b : blocks)
        if (!problem.IsParameterBlockConstant(b)) options.parameter_blocks.push_back(b);
    ceres::CRSMatrix jac;
    problem.Evaluate(options, nullptr, nullptr, nullptr, &jac);
    Eigen::MatrixXd jd = Eigen::MatrixXd::Zero(jac.num_rows, jac.num_cols);
    for (int r = 0; r < jac.num_rows; ++r)
        for (int k = jac.rows[r]; k < jac.rows[r + 1]; ++k) jd(r, jac.cols[k]) = jac.values[k];
    for (Eigen::Index k = 0; k < jd.cols(); ++k)
        if (jd.col(k).norm() > 0.0) jd.col(k).normalize();
    const Eigen::VectorXd ev =
        Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(jd.transpose() * jd).eigenvalues();
    return ev.minCoeff() > 0.0 ? ev.maxCoeff() / ev.minCoeff() : INFINITY;
}

}  // namespace imuwb::calib
