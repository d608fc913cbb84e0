// SPDX-License-Identifier: GPL-3.0-or-later
#include "imuwb/calib/gyro_noise_fit.h"

#include <ceres/ceres.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "fit_statistics.h"

namespace imuwb::calib {

namespace {

// AVAR of the model from the logarithms of (N, B, K, sigma, beta).
template <class T>
T modelAvar(const T* p, double tau_s) {
    using std::exp;
    const T n = exp(p[0]), b = exp(p[1]), k = exp(p[2]), sigma = exp(p[3]), beta = exp(p[4]);
    const T tau(tau_s);
    const T t = T(1.0) / beta;
    const T q = T(2.0) * sigma * sigma / t;
    const T x = tau / t;
    const T gm =
        q * t * t / tau * (T(1.0) - (T(3.0) - T(4.0) * exp(-x) + exp(-T(2.0) * x)) / (T(2.0) * x));
    return n * n / tau + T(2.0 * std::numbers::ln2 / std::numbers::pi) * b * b +
           k * k * tau / T(3.0) + gm;
}

struct LogAvarResidual {
    LogAvarResidual(double tau, double avar, double weight)
        : tau_(tau), log_avar_(std::log(avar)), weight_(weight) {}
    template <class T>
    bool operator()(const T* p, T* r) const {
        r[0] = T(weight_) * (log(modelAvar(p, tau_)) - T(log_avar_));
        return true;
    }
    double tau_, log_avar_, weight_;
};

}  // namespace

double GyroNoiseModel::discrete_bias_variance(double dt_s) const {
    return gm_sigma_radps * gm_sigma_radps * (1.0 - std::exp(-2.0 * gm_beta_per_s * dt_s));
}

double gyroNoiseAllanVariance(const GyroNoiseModel& m, double tau_s) {
    const double p[5] = {std::log(std::max(m.white_noise_radps_sqrthz, 1e-300)),
                         std::log(std::max(m.bias_instability_radps, 1e-300)),
                         std::log(std::max(m.rate_random_walk_radps_sqrts, 1e-300)),
                         std::log(std::max(m.gm_sigma_radps, 1e-300)),
                         std::log(std::max(m.gm_beta_per_s, 1e-300))};
    return modelAvar(p, tau_s);
}

GyroNoiseModel fitGyroNoise(const std::vector<AllanPoint>& adev) {
    std::vector<AllanPoint> pts;
    for (const AllanPoint& a : adev)
        if (a.adev > 0.0 && std::isfinite(a.adev) && a.clusters > 0) pts.push_back(a);
    if (pts.size() < 6)
        throw CalibrationRefused(
            "only " + std::to_string(pts.size()) +
            " Allan deviation points (need 6): record the still board for longer");
    const auto min_it = std::min_element(
        pts.begin(), pts.end(), [](const auto& a, const auto& b) { return a.adev < b.adev; });
    double p[5] = {
        std::log(pts.front().adev * std::sqrt(pts.front().tau_s)), std::log(0.1 * min_it->adev),
        std::log(1e-3 * min_it->adev / std::sqrt(pts.back().tau_s)), std::log(1.5 * min_it->adev),
        std::log(1.0 / std::max(min_it->tau_s, pts.front().tau_s))};
    ceres::Problem problem;
    const double tau0 = pts.front().tau_s;
    for (const AllanPoint& a : pts) {
        // Independent clusters ~ N tau0 / tau; the relative error of AVAR ~ sqrt(2 / clusters).
        const double independent = std::max(1.0, static_cast<double>(a.clusters) * tau0 / a.tau_s);
        const double weight = std::sqrt(independent / 2.0);
        problem.AddResidualBlock(new ceres::AutoDiffCostFunction<LogAvarResidual, 1, 5>(
                                     new LogAvarResidual(a.tau_s, a.adev * a.adev, weight)),
                                 nullptr, p);
    }
    // Each term must stay physically possible but may vanish.
    for (int i = 0; i < 4; ++i) problem.SetParameterLowerBound(p, i, std::log(1e-12));
    problem.SetParameterLowerBound(p, 4, std::log(1e-7));
    problem.SetParameterUpperBound(p, 4, std::log(10.0 / tau0));
    ceres::Solver::Options options;
    options.linear_solver_type = ceres::DENSE_QR;
    options.max_num_iterations = 500;
    ceres::Solver::Summary summary;
    ceres::Solve(options, &problem, &summary);
    if (!summary.IsSolutionUsable())
        throw CalibrationRefused("the gyro noise fit did not converge: " + summary.message);
    GyroNoiseModel m;
    m.white_noise_radps_sqrthz = std::exp(p[0]);
    m.bias_instability_radps = std::exp(p[1]);
    m.rate_random_walk_radps_sqrts = std::exp(p[2]);
    m.gm_sigma_radps = std::exp(p[3]);
    m.gm_beta_per_s = std::exp(p[4]);
    double ss = 0.0;
    for (const AllanPoint& a : pts) {
        const double d =
            std::log10(gyroNoiseAllanVariance(m, a.tau_s)) - std::log10(a.adev * a.adev);
        ss += d * d;
    }
    m.fit_rms_log10 = std::sqrt(ss / static_cast<double>(pts.size()));
    // sigma(x) = x sigma(ln x) to first order.
    if (const auto c = scaledCovariance(problem, {p}, 1.0)) {
        const Eigen::VectorXd sd = c->diagonal().cwiseMax(0.0).cwiseSqrt();
        m.white_noise_sigma = m.white_noise_radps_sqrthz * sd(0);
        m.bias_instability_sigma = m.bias_instability_radps * sd(1);
        m.rate_random_walk_sigma = m.rate_random_walk_radps_sqrts * sd(2);
        m.gm_sigma_sigma = m.gm_sigma_radps * sd(3);
        m.gm_beta_sigma = m.gm_beta_per_s * sd(4);
    }
    return m;
}

}  // namespace imuwb::calib
