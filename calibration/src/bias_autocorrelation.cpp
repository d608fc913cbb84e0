// SPDX-License-Identifier: GPL-3.0-or-later
#include "imuwb/calib/bias_autocorrelation.h"

#include <ceres/ceres.h>

#include <algorithm>
#include <cmath>
#include <string>

namespace imuwb::calib {

namespace {

// sigma and beta as logarithms (positive), c0 free.
struct AutocovarianceResidual {
    AutocovarianceResidual(double tau, double c, double scale) : tau_(tau), c_(c), scale_(scale) {}
    template <class T>
    bool operator()(const T* log_sigma2, const T* log_beta, const T* c0, T* r) const {
        r[0] = (exp(log_sigma2[0] - exp(log_beta[0]) * T(tau_)) + c0[0] - T(c_)) / T(scale_);
        return true;
    }
    double tau_, c_, scale_;
};

}  // namespace

BiasAutocorrelationFit fitBiasAutocorrelation(const std::vector<double>& rate, double dt,
                                              double beta_guess) {
    const double length = dt * static_cast<double>(rate.size());
    if (!(beta_guess > 0.0) || !(dt > 0.0) || length * beta_guess < 10.0)
        throw CalibrationRefused(
            "the still record lasts fewer than ten correlation times of the gyro bias: record "
            "for longer to cross-check beta");
    BiasAutocorrelationFit out;
    const auto block = std::max<std::size_t>(1, static_cast<std::size_t>(0.05 / beta_guess / dt));
    out.block_s = static_cast<double>(block) * dt;
    std::vector<double> y(rate.size() / block);
    for (std::size_t j = 0; j < y.size(); ++j) {
        double s = 0.0;
        for (std::size_t i = 0; i < block; ++i) s += rate[j * block + i];
        y[j] = s / static_cast<double>(block);
    }
    double mean = 0.0;
    for (double v : y) mean += v;
    mean /= static_cast<double>(y.size());
    for (double& v : y) v -= mean;
    const std::size_t max_lag =
        std::min(y.size() / 4, static_cast<std::size_t>(3.0 / beta_guess / out.block_s));
    if (max_lag < 4) throw CalibrationRefused("too few blocks for the bias autocorrelation");
    std::vector<double> c(max_lag + 1, 0.0);
    for (std::size_t lag = 0; lag <= max_lag; ++lag) {
        double s = 0.0;
        for (std::size_t j = 0; j + lag < y.size(); ++j) s += y[j] * y[j + lag];
        c[lag] = s / static_cast<double>(y.size());  // the biased estimator: smaller variance
    }
    out.lags = max_lag;
    double log_sigma2 = std::log(std::max(c[1], 1e-30));
    double log_beta = std::log(beta_guess);
    double c0 = 0.0;
    ceres::Problem problem;
    const double scale = std::max(std::abs(c[1]), 1e-30);
    for (std::size_t lag = 1; lag <= max_lag; ++lag)
        problem.AddResidualBlock(
            new ceres::AutoDiffCostFunction<AutocovarianceResidual, 1, 1, 1, 1>(
                new AutocovarianceResidual(static_cast<double>(lag) * out.block_s, c[lag], scale)),
            nullptr, &log_sigma2, &log_beta, &c0);
    problem.SetParameterUpperBound(&log_beta, 0, std::log(1.0 / out.block_s));
    ceres::Solver::Options options;
    options.linear_solver_type = ceres::DENSE_QR;
    options.max_num_iterations = 200;
    ceres::Solver::Summary summary;
    ceres::Solve(options, &problem, &summary);
    if (!summary.IsSolutionUsable())
        throw CalibrationRefused("the bias autocorrelation fit did not converge: " +
                                 summary.message);
    out.sigma_radps = std::sqrt(std::exp(log_sigma2));
    out.beta_per_s = std::exp(log_beta);
    out.offset_radps2 = c0;
    out.beta_cramer_rao_sigma_per_s = std::sqrt(2.0 * out.beta_per_s / length);
    return out;
}

}  // namespace imuwb::calib
