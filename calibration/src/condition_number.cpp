// SPDX-License-Identifier: GPL-3.0-or-later
#include "condition_number.h"

#include <ceres/ceres.h>

#include <Eigen/Eigenvalues>
#include <cmath>

namespace imuwb::calib {

double scaledConditionNumber(ceres::Problem& problem) {
    ceres::CRSMatrix jac;
    problem.Evaluate(ceres::Problem::EvaluateOptions(), nullptr, nullptr, nullptr, &jac);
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
