// SPDX-License-Identifier: GPL-3.0-or-later
#include "imuwb/calib/magnetometer_fit.h"

#include "fit_statistics.h"

#include <ceres/ceres.h>

#include <Eigen/Eigenvalues>
#include <array>
#include <cmath>
#include <numbers>

namespace imuwb::calib {

namespace {

// W' from its six parameters (w00, w11, w22, w01, w02, w12).
template <class T>
Eigen::Matrix<T, 3, 3> symmetric(const T* w) {
    Eigen::Matrix<T, 3, 3> m;
    m << w[0], w[3], w[4],  //
        w[3], w[1], w[5],   //
        w[4], w[5], w[2];
    return m;
}

struct SphereResidual {
    explicit SphereResidual(const Vec3& m) : m_(m) {}
    template <class T>
    bool operator()(const T* w, const T* b, T* r) const {
        const Eigen::Matrix<T, 3, 1> d(T(m_.x()) - b[0], T(m_.y()) - b[1], T(m_.z()) - b[2]);
        r[0] = (symmetric(w) * d).norm() - T(1.0);
        return true;
    }
    Vec3 m_;
};

// At most one sample per equal-area cell of about angle_rad (203 x 203 cells at 1 deg), so that
// one region of the sphere cannot dominate; O(N), unlike comparing every pair.
std::vector<Vec3> thin(const std::vector<Vec3>& raw, const Vec3& centre, double angle_rad) {
    const int n =
        std::max(4, static_cast<int>(std::round(std::sqrt(4.0 * std::numbers::pi) / angle_rad)));
    std::vector<char> taken(static_cast<std::size_t>(n * n), 0);
    std::vector<Vec3> kept;
    for (const Vec3& m : raw) {
        const Vec3 d = (m - centre).normalized();
        const int band = std::clamp(static_cast<int>((d.z() + 1.0) * 0.5 * n), 0, n - 1);
        const double lon = std::atan2(d.y(), d.x()) + std::numbers::pi;
        const int sector =
            std::clamp(static_cast<int>(lon / (2.0 * std::numbers::pi) * n), 0, n - 1);
        char& t = taken[static_cast<std::size_t>(band * n + sector)];
        if (t) continue;
        t = 1;
        kept.push_back(m);
    }
    return kept;
}

double rmsResidual(const std::vector<Vec3>& samples, const Eigen::Matrix3d& w, const Vec3& b) {
    if (samples.empty()) return 0.0;
    double sum = 0.0;
    for (const Vec3& m : samples) {
        const double r = (w * (m - b)).norm() - 1.0;
        sum += r * r;
    }
    return std::sqrt(sum / static_cast<double>(samples.size()));
}

std::string percent(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.1f %%", v);
    return buf;
}

}  // namespace

MagnetometerFit fitMagnetometer(const std::vector<Vec3>& raw, const MagnetometerFitOptions& o) {
    for (std::size_t i = 0; i < raw.size(); ++i)
        if (!raw[i].allFinite())
            throw CalibrationRefused("magnetometer sample " + std::to_string(i) + " is not finite");
    if (raw.size() < o.min_samples)
        throw CalibrationRefused("too few magnetometer samples: " + std::to_string(raw.size()) +
                                 " (need " + std::to_string(o.min_samples) + ")");
    Vec3 centre = Vec3::Zero();
    for (const Vec3& m : raw) centre += m;
    centre /= static_cast<double>(raw.size());

    // A cloud that is flat or a point cannot determine an ellipsoid: the board was turned about
    // one axis only, or not at all. Its thinnest principal spread tells (a sphere of radius R
    // has R / sqrt(3) along every axis; 5 uT is a tenth of that for the weakest earth field).
    Eigen::Matrix3d spread = Eigen::Matrix3d::Zero();
    for (const Vec3& m : raw) spread += (m - centre) * (m - centre).transpose();
    spread /= static_cast<double>(raw.size());
    const double thinnest = std::sqrt(std::max(
        0.0, Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(spread).eigenvalues().minCoeff()));
    constexpr double kMinSpread_uT = 5.0;
    if (thinnest < kMinSpread_uT)
        throw CalibrationRefused(
            "the samples span only " + std::to_string(thinnest).substr(0, 4) +
            " uT in their thinnest direction: the board was turned about one axis "
            "only, or not at all; turn it through all orientations");
    const std::vector<Vec3> kept = thin(raw, centre, o.thinning_angle_rad);
    std::size_t rejected = 0;
    double outlier_limit = 0.0;
    std::vector<Vec3> fit_set, holdout;
    const auto every =
        static_cast<std::size_t>(std::max(2.0, std::round(1.0 / o.holdout_fraction)));
    for (std::size_t i = 0; i < kept.size(); ++i)
        (i % every == every - 1 ? holdout : fit_set).push_back(kept[i]);
    if (fit_set.size() < 20)
        throw CalibrationRefused(
            "the samples cover too few directions: " + std::to_string(kept.size()) +
            " distinct directions (need at least 25); turn the board through all "
            "orientations");

    double radius = 0.0;
    for (const Vec3& m : fit_set) radius += (m - centre).norm();
    radius /= static_cast<double>(fit_set.size());
    std::array<double, 6> w = {1.0 / radius, 1.0 / radius, 1.0 / radius, 0.0, 0.0, 0.0};
    std::array<double, 3> b = {centre.x(), centre.y(), centre.z()};

    ceres::Problem problem;
    std::vector<ceres::ResidualBlockId> blocks;
    for (const Vec3& m : fit_set) {
        blocks.push_back(problem.AddResidualBlock(
            new ceres::AutoDiffCostFunction<SphereResidual, 1, 6, 3>(new SphereResidual(m)),
            new ceres::HuberLoss(o.huber_delta), w.data(), b.data()));
    }
    ceres::Solver::Options options;
    options.linear_solver_type = ceres::DENSE_QR;
    options.max_num_iterations = 100;
    options.function_tolerance = 1e-12;
    options.parameter_tolerance = 1e-12;
    options.num_threads = 1;
    ceres::Solver::Summary summary;
    auto solve = [&] {
        ceres::Solve(options, &problem, &summary);
        if (!summary.IsSolutionUsable() || summary.termination_type == ceres::NO_CONVERGENCE)
            throw CalibrationRefused("the magnetometer fit did not converge: " + summary.message);
    };
    solve();
    // Outliers (a spike, a sample taken next to a magnet): the Huber loss only bounds their
    // pull, so samples beyond max(5 robust sigmas, 2 % of the field) go and the fit is redone.
    // Robust sigma = 1.4826 median |r| (the MAD of a normal distribution).
    {
        const Eigen::Matrix3d w_first = symmetric(w.data());
        const Vec3 b_first(b[0], b[1], b[2]);
        std::vector<double> abs_r(fit_set.size());
        for (std::size_t i = 0; i < fit_set.size(); ++i)
            abs_r[i] = std::abs((w_first * (fit_set[i] - b_first)).norm() - 1.0);
        std::vector<double> sorted = abs_r;
        std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
        outlier_limit = std::max(5.0 * 1.4826 * sorted[sorted.size() / 2], 0.02);
        std::vector<Vec3> inliers;
        for (std::size_t i = 0; i < fit_set.size(); ++i) {
            if (abs_r[i] <= outlier_limit) {
                inliers.push_back(fit_set[i]);
            } else {
                problem.RemoveResidualBlock(blocks[i]);
                ++rejected;
            }
        }
        if (rejected > 0) {
            fit_set = std::move(inliers);
            solve();
        }
        // The same limit on the hold-out, so one spike there cannot fail a good fit.
        std::vector<Vec3> kept_out;
        for (const Vec3& m : holdout) {
            if (std::abs((w_first * (m - b_first)).norm() - 1.0) <= outlier_limit)
                kept_out.push_back(m);
            else
                ++rejected;
        }
        holdout = std::move(kept_out);
    }

    const Eigen::Matrix3d w_fit = symmetric(w.data());
    const Vec3 b_fit(b[0], b[1], b[2]);
    const double det = w_fit.determinant();
    if (!(det > 0.0) ||
        Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(w_fit).eigenvalues().minCoeff() <= 0.0)
        throw CalibrationRefused(
            "the fitted soft-iron matrix is not positive definite: the data do not "
            "describe an ellipsoid");
    const double field = std::cbrt(1.0 / det);
    if (field < o.min_field_uT || field > o.max_field_uT)
        throw CalibrationRefused("the field strength is " + std::to_string(field) +
                                 " uT, outside " + std::to_string(o.min_field_uT) + ".." +
                                 std::to_string(o.max_field_uT) +
                                 " uT: not the earth's field (wrong units, or a magnet nearby)");

    MagnetometerFit out;
    MagnetometerCalibration& c = out.calibration;
    c.soft_iron = w_fit * field;  // det = 1
    c.hard_iron_uT = b_fit;
    c.field_norm_uT = field;

    // Covariance of (w, b), scaled by the residual variance s^2 = sum r^2 / (n - 9).
    const double rms_fit = rmsResidual(fit_set, w_fit, b_fit);
    const double dof = std::max(1.0, static_cast<double>(fit_set.size()) - 9.0);
    const double s2 = rms_fit * rms_fit * static_cast<double>(fit_set.size()) / dof;
    // The Huber loss leaves inliers unweighted, so the unit-variance covariance is scaled by s^2.
    if (const auto joint = scaledCovariance(problem, {w.data(), b.data()}, s2)) {
        const Eigen::Matrix<double, 6, 6> cw = joint->topLeftCorner<6, 6>();
        const Eigen::Matrix3d cb = joint->bottomRightCorner<3, 3>();
        c.hard_iron_sigma_uT = cb.diagonal().cwiseSqrt();
        const std::array<std::pair<int, int>, 6> idx = {
            {{0, 0}, {1, 1}, {2, 2}, {0, 1}, {0, 2}, {1, 2}}};
        for (int k = 0; k < 6; ++k) {
            const double sd = std::sqrt(std::max(0.0, cw(k, k))) * field;  // W = W' B
            c.soft_iron_sigma(idx[k].first, idx[k].second) = sd;
            c.soft_iron_sigma(idx[k].second, idx[k].first) = sd;
        }
        // B = det(W')^(-1/3): dB/dw_k = -B/3 tr(W'^-1 dW'/dw_k).
        const Eigen::Matrix3d inv = w_fit.inverse();
        Eigen::Matrix<double, 1, 6> jb;
        for (int k = 0; k < 6; ++k) {
            const auto [i, j] = idx[k];
            jb(k) = -field / 3.0 * (i == j ? inv(i, i) : 2.0 * inv(i, j));
        }
        c.field_norm_sigma_uT = std::sqrt(std::max(0.0, (jb * cw * jb.transpose())(0, 0)));
    }

    MagnetometerQuality& q = out.quality;
    q.condition_number = scaledConditionNumber(problem);

    // Quality on every input sample (calibrated directions), the fit set and the hold-out.
    std::vector<Vec3> directions;
    directions.reserve(raw.size());
    double norm_sum = 0.0, norm_sum2 = 0.0;
    for (const Vec3& m : raw) {
        const Vec3 cal = c.soft_iron * (m - b_fit);
        directions.push_back(cal.normalized());
        const double n = cal.norm() / field;
        norm_sum += n;
        norm_sum2 += n * n;
    }
    // Wobble: how far the calibrated cloud's own centre is from the origin, by an algebraic
    // sphere fit |x|^2 = 2 c.x + k on the calibrated, thinned samples (linear least squares);
    // unlike the mean it does not depend on how long each orientation was held.
    Eigen::MatrixXd a(fit_set.size(), 4);
    Eigen::VectorXd rhs(fit_set.size());
    for (std::size_t i = 0; i < fit_set.size(); ++i) {
        const Vec3 x = c.soft_iron * (fit_set[i] - b_fit);
        a.row(static_cast<Eigen::Index>(i)) << 2.0 * x.x(), 2.0 * x.y(), 2.0 * x.z(), 1.0;
        rhs(static_cast<Eigen::Index>(i)) = x.squaredNorm();
    }
    const Vec3 cloud_centre = a.colPivHouseholderQr().solve(rhs).head<3>();
    const double count = static_cast<double>(raw.size());
    const SphereCoverage coverage = sphereCoverage(directions);
    q.samples_in = raw.size();
    q.samples_used = fit_set.size();
    q.samples_held_out = holdout.size();
    q.samples_rejected = rejected;
    q.residual_rms_pct = 100.0 * rms_fit;
    q.holdout_rms_pct = 100.0 * rmsResidual(holdout, w_fit, b_fit);
    q.coverage_percent = coverage.percentHit();
    q.motioncal_gaps = coverage.motionCalGaps();
    q.motioncal_variance_pct =
        100.0 * std::sqrt(std::max(0.0, norm_sum2 / count - std::pow(norm_sum / count, 2)));
    q.motioncal_wobble_pct = 100.0 * cloud_centre.norm() / field;
    q.motioncal_fit_error_pct = q.residual_rms_pct;
    q.loss = "huber(" + std::to_string(o.huber_delta).substr(0, 4) + ")";
    q.gaps = coverage.missingAxes("the earth's field");
    if (q.coverage_percent < o.min_coverage_percent) {
        std::string why = "the samples cover " + percent(q.coverage_percent) +
                          " of the sphere (need " + percent(o.min_coverage_percent) + ")";
        for (const auto& g : q.gaps) why += "; " + g;
        throw CalibrationRefused(why + ": turn the board through all orientations");
    }
    std::string fails;
    auto check = [&](bool ok, const std::string& what) {
        if (!ok) fails += (fails.empty() ? "" : ", ") + what;
    };
    check(q.motioncal_gaps < 15.0,
          "gaps " + std::to_string(q.motioncal_gaps).substr(0, 5) + " >= 15");
    check(q.motioncal_variance_pct < 4.5,
          "variance " + percent(q.motioncal_variance_pct) + " >= 4.5 %");
    check(q.motioncal_wobble_pct < 4.0, "wobble " + percent(q.motioncal_wobble_pct) + " >= 4 %");
    check(q.motioncal_fit_error_pct < 5.0,
          "fit error " + percent(q.motioncal_fit_error_pct) + " >= 5 %");
    check(q.holdout_rms_pct < 1.6, "hold-out residual " + percent(q.holdout_rms_pct) +
                                       " >= 1.6 % (ArduPilot's strict gate)");
    q.passed = fails.empty();
    q.verdict =
        q.passed
            ? "pass (gaps < 15, variance < 4.5 %, wobble < 4 %, fit error < 5 %, hold-out < 1.6 %)"
            : "fail: " + fails;
    return out;
}

}  // namespace imuwb::calib
