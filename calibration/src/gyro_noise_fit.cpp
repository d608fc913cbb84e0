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
    // For tau << T the bracket cancels to x^2 / 3 - x^3 / 4 + 7 x^4 / 60 - ... (its Taylor
    // series): evaluated as written it loses every digit and gives 0/0 for a long correlation
    // time, so the series is used there (relative error below x^3).
    const T gm = x < T(1e-2)
                     ? q * tau * (T(1.0 / 3.0) - x / T(4.0) + T(7.0 / 60.0) * x * x)
                     : q * t * t / tau *
                           (T(1.0) - (T(3.0) - T(4.0) * exp(-x) + exp(-T(2.0) * x)) / (T(2.0) * x));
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
    const double tau0 = pts.front().tau_s;
    auto addResiduals = [&](ceres::Problem& problem, double* q) {
        for (const AllanPoint& a : pts) {
            // Independent clusters ~ N tau0 / tau; the relative error of AVAR ~ sqrt(2 /
            // clusters).
            const double independent =
                std::max(1.0, static_cast<double>(a.clusters) * tau0 / a.tau_s);
            problem.AddResidualBlock(
                new ceres::AutoDiffCostFunction<LogAvarResidual, 1, 5>(
                    new LogAvarResidual(a.tau_s, a.adev * a.adev, std::sqrt(independent / 2.0))),
                nullptr, q);
        }
    };
    const double tau_first = pts.front().tau_s, tau_last = pts.back().tau_s;
    const double max_adev =
        std::max_element(pts.begin(), pts.end(), [](const auto& a, const auto& b) {
            return a.adev < b.adev;
        })->adev;
    auto resolved = [&](const double* q) {
        const double correlation_time = std::exp(-q[4]);
        return correlation_time >= 2.0 * tau_first && correlation_time <= 0.5 * tau_last;
    };
    // One fit from a start whose Gauss-Markov correlation time is `start_tau`; its cost.
    auto fitFrom = [&](double start_tau, double start_adev, double* q) {
        q[0] = std::log(pts.front().adev * std::sqrt(tau_first));
        q[1] = std::log(0.1 * min_it->adev);
        q[2] = std::log(1e-3 * min_it->adev / std::sqrt(tau_last));
        q[3] = std::log(1.5 * start_adev);
        q[4] = std::log(1.0 / start_tau);
        ceres::Problem problem;
        addResiduals(problem, q);
        // Each term must stay physically possible but may vanish; and none may exceed the
        // measured deviation a hundredfold anywhere in the record (without upper bounds a term
        // the data do not constrain can run to exp(500) and overflow the residuals).
        for (int i = 0; i < 4; ++i) problem.SetParameterLowerBound(q, i, std::log(1e-12));
        const double cap = std::log(100.0 * max_adev);
        problem.SetParameterUpperBound(q, 0, cap + 0.5 * std::log(tau_last));
        problem.SetParameterUpperBound(q, 1, cap);
        problem.SetParameterUpperBound(q, 2, cap - 0.5 * std::log(tau_first));
        problem.SetParameterUpperBound(q, 3, cap);
        problem.SetParameterLowerBound(q, 4, std::log(1e-7));
        problem.SetParameterUpperBound(q, 4, std::log(10.0 / tau0));
        ceres::Solver::Options options;
        options.linear_solver_type = ceres::DENSE_QR;
        options.max_num_iterations = 500;
        ceres::Solver::Summary summary;
        ceres::Solve(options, &problem, &summary);
        return summary.IsSolutionUsable() ? summary.final_cost : INFINITY;
    };
    // Start at the Allan minimum, where a Gauss-Markov bias usually shows. A start on the wrong
    // side of the hump can end where the term mimics white noise (its correlation time outside
    // the record's tau range); then every octave inside the range is tried as a start and the
    // cheapest resolved solution kept. (Always taking the cheapest of all starts is worse on
    // 2 h records: it trades the Gauss-Markov term for bias instability and rate random walk.)
    double p[5];
    double cost = fitFrom(std::max(min_it->tau_s, tau_first), min_it->adev, p);
    if (!std::isfinite(cost) || !resolved(p)) {
        double best = INFINITY;
        for (const AllanPoint& a : pts) {
            if (a.tau_s < 4.0 * tau_first || a.tau_s > 0.5 * tau_last) continue;
            double q[5];
            const double c = fitFrom(a.tau_s, a.adev, q);
            if (c < best && resolved(q)) {
                best = c;
                std::copy(q, q + 5, p);
            }
        }
        if (std::isfinite(best)) cost = best;
    }
    if (!std::isfinite(cost)) throw CalibrationRefused("the gyro noise fit did not converge");
    // The covariance at the chosen solution.
    ceres::Problem problem;
    addResiduals(problem, p);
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
    m.gm_resolved = resolved(p);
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
