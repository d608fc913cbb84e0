// SPDX-License-Identifier: GPL-3.0-or-later
#include "imuwb/calib/accelerometer_fit.h"

#include <ceres/ceres.h>

#include <Eigen/Eigenvalues>
#include <array>
#include <cmath>
#include <limits>

#include "fit_statistics.h"
#include "imuwb/calib/sphere_coverage.h"

namespace imuwb::calib {

namespace {

// r = |T K (a - b)| / g - 1 with T lower unit-triangular from m.
struct GravityResidual {
    GravityResidual(const Vec3& a, double g) : a_(a), g_(g) {}
    template <class T>
    bool operator()(const T* b, const T* k, const T* m, T* r) const {
        const T dx = T(a_.x()) - b[0], dy = T(a_.y()) - b[1], dz = T(a_.z()) - b[2];
        const T x = k[0] * dx, y = k[1] * dy, z = k[2] * dz;
        const T cx = x, cy = m[0] * x + y, cz = m[1] * x + m[2] * y + z;
        r[0] = ceres::sqrt(cx * cx + cy * cy + cz * cz) / T(g_) - T(1.0);
        return true;
    }
    Vec3 a_;
    double g_;
};

struct ModelFit {
    std::array<double, 3> b{}, k{1.0, 1.0, 1.0}, m{};
    double rss = 0.0;
    Eigen::Matrix<double, 9, 9> covariance = Eigen::Matrix<double, 9, 9>::Zero();
    double condition = 0.0;
};

// residual_floor: the variance a residual has from the sensor's noise alone (the poses' means
// are not exact); the residuals' own variance is taken when larger, and it is the only one
// when no residual is left over (as many poses as parameters).
ModelFit fitModel(const std::vector<Vec3>& means, double g, bool misalignment,
                  double residual_floor) {
    ModelFit f;
    ceres::Problem problem;
    for (const Vec3& a : means)
        problem.AddResidualBlock(
            new ceres::AutoDiffCostFunction<GravityResidual, 1, 3, 3, 3>(new GravityResidual(a, g)),
            nullptr, f.b.data(), f.k.data(), f.m.data());
    if (!misalignment) problem.SetParameterBlockConstant(f.m.data());
    ceres::Solver::Options options;
    options.linear_solver_type = ceres::DENSE_QR;
    options.max_num_iterations = 200;
    options.function_tolerance = 1e-15;
    options.parameter_tolerance = 1e-15;
    options.gradient_tolerance = 1e-15;
    ceres::Solver::Summary summary;
    ceres::Solve(options, &problem, &summary);
    if (!summary.IsSolutionUsable())
        throw CalibrationRefused("the accelerometer fit did not converge: " + summary.message);
    f.rss = 2.0 * summary.final_cost;
    const int p = misalignment ? 9 : 6;
    const double s2 = std::max(residual_floor, means.size() > static_cast<std::size_t>(p)
                                                   ? f.rss / static_cast<double>(means.size() - p)
                                                   : 0.0);
    std::vector<const double*> blocks = {f.b.data(), f.k.data()};
    if (misalignment) blocks.push_back(f.m.data());
    if (const auto c = scaledCovariance(problem, blocks, s2))
        f.covariance.topLeftCorner(c->rows(), c->cols()) = *c;
    f.condition = scaledConditionNumber(problem);
    return f;
}

}  // namespace

AccelerometerFit fitAccelerometer(const std::vector<StillInterval>& poses,
                                  const AccelerometerFitOptions& o) {
    std::vector<Vec3> means;
    std::vector<Vec3> down;  // the direction gravity pulls, in body axes
    for (std::size_t i = 0; i < poses.size(); ++i) {
        if (!poses[i].mean_acc_mps2.allFinite() || poses[i].mean_acc_mps2.norm() < 1.0)
            throw CalibrationRefused("still pose " + std::to_string(i) +
                                     " has no usable accelerometer reading");
        means.push_back(poses[i].mean_acc_mps2);
        down.push_back(-poses[i].mean_acc_mps2.normalized());
    }
    std::size_t distinct = 0;
    for (std::size_t i = 0; i < down.size(); ++i) {
        bool near = false;
        for (std::size_t j = 0; j < i && !near; ++j)
            near =
                std::acos(std::clamp(down[i].dot(down[j]), -1.0, 1.0)) < o.distinct_pose_angle_rad;
        distinct += !near;
    }
    const SphereCoverage coverage = sphereCoverage(down);
    AccelerometerFit out;
    out.quality.gaps = coverage.missingAxes("gravity (down)");
    if (distinct < o.min_poses) {
        std::string why = "only " + std::to_string(distinct) + " distinct still pose" +
                          (distinct == 1 ? "" : "s") + " (need " + std::to_string(o.min_poses) +
                          ")";
        for (const auto& g : out.quality.gaps) why += "; " + g;
        throw CalibrationRefused(why + ": hold the board still in more orientations");
    }
    // A residual's variance from the sensor's noise alone: a pose's mean of N samples with a
    // per-axis variance v is off by v / N along gravity, and the residual is a fraction of g.
    double residual_floor = 0.0;
    for (const StillInterval& iv : poses)
        residual_floor +=
            iv.acc_variance_mps2sq / (static_cast<double>(iv.last - iv.first + 1) * o.gravity_mps2 *
                                      o.gravity_mps2 * static_cast<double>(poses.size()));
    const double n = static_cast<double>(means.size());
    // AICc (Hurvich and Tsai 1989): AIC + 2p(p + 1) / (n - p - 1), defined for n > p + 1. With
    // fewer poses to spare a model fits them exactly, its residual says nothing of it, and AIC
    // always took the larger model (8 poses gave 9 parameters, misalignment 8.6 deg off, every
    // sigma 0). So the nine-parameter model is a candidate only with p + 2 = 11 distinct poses.
    // A floor on the RSS keeps the logarithm finite for noise-free data.
    auto aicc = [&](const ModelFit& f, int p) {
        if (n <= p + 1.0) return std::numeric_limits<double>::infinity();  // undefined
        return n * std::log(std::max(f.rss, 1e-30) / n) + 2.0 * p + 2.0 * p * (p + 1) / (n - p - 1);
    };
    const ModelFit six = fitModel(means, o.gravity_mps2, false, residual_floor);
    out.quality.aic_6 = aicc(six, 6);
    constexpr std::size_t kNineParameterPoses = 11;
    const bool nine_candidate = distinct >= kNineParameterPoses;
    const ModelFit nine =
        nine_candidate ? fitModel(means, o.gravity_mps2, true, residual_floor) : ModelFit{};
    out.quality.aic_9 = nine_candidate ? aicc(nine, 9) : std::numeric_limits<double>::infinity();
    const bool use_nine = out.quality.aic_9 < out.quality.aic_6;
    const ModelFit& f = use_nine ? nine : six;
    out.quality.parameters = use_nine ? 9 : 6;
    out.quality.poses = means.size();
    out.quality.residual_rms_mg = 1000.0 * std::sqrt(f.rss / n);  // residuals are fractions of g
    out.quality.condition_number = f.condition;
    AccelerometerCalibration& c = out.calibration;
    c.bias_mps2 = Vec3(f.b[0], f.b[1], f.b[2]);
    c.scale = Vec3(f.k[0], f.k[1], f.k[2]);
    c.misalignment_rad = Vec3(f.m[0], f.m[1], f.m[2]);
    const Eigen::Matrix<double, 9, 1> sd = f.covariance.diagonal().cwiseMax(0.0).cwiseSqrt();
    c.bias_sigma_mps2 = sd.segment<3>(0);
    c.scale_sigma = sd.segment<3>(3);
    c.misalignment_sigma_rad = sd.segment<3>(6);
    return out;
}

}  // namespace imuwb::calib
