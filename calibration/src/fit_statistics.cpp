// SPDX-License-Identifier: GPL-3.0-or-later
#include "fit_statistics.h"

#include <ceres/ceres.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <vector>

namespace imuwb::calib {

double median(std::vector<double> values) {
    const auto mid = values.begin() + static_cast<std::ptrdiff_t>(values.size() / 2);
    std::nth_element(values.begin(), mid, values.end());
    return *mid;
}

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

std::optional<Eigen::MatrixXd> scaledCovariance(ceres::Problem& problem,
                                                const std::vector<const double*>& blocks,
                                                double residual_variance) {
    ceres::Covariance::Options options;
    options.algorithm_type = ceres::DENSE_SVD;
    options.null_space_rank = -1;
    ceres::Covariance covariance(options);
    if (!covariance.Compute(blocks, &problem)) return std::nullopt;
    Eigen::Index size = 0;
    for (const double* b : blocks) size += problem.ParameterBlockSize(b);
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> c(size, size);
    if (!covariance.GetCovarianceMatrix(blocks, c.data())) return std::nullopt;
    return Eigen::MatrixXd(c * residual_variance);
}

}  // namespace imuwb::calib
