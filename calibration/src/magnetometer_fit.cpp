// SPDX-License-Identifier: GPL-3.0-or-later
#include "imuwb/calib/magnetometer_fit.h"

#include "fit_statistics.h"

#include <ceres/ceres.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <optional>
#include <random>
#include <set>

namespace imuwb::calib {

namespace {

// Enough for any sphere the refusals let through; a fit that needs more is not determined.
constexpr int kMaxIterations = 200;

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
// one region of the sphere cannot dominate; O(N), unlike comparing every pair. The sample kept
// for a cell is the one after the sample that first fell into it: keeping that first sample
// itself selects samples by their own noise (the one whose noise carried it across the cell's
// edge first), and with the cells centred on the raw centroid, not on the unknown hard iron,
// that selection has a radial part that moved the hard iron by 1-2 of its sigmas on a full
// tumble (bench/magnetometer_sigma_coverage). The next sample's noise is independent of it.
std::vector<Vec3> thin(const std::vector<Vec3>& raw, const Vec3& centre, double angle_rad) {
    const int n =
        std::max(4, static_cast<int>(std::round(std::sqrt(4.0 * std::numbers::pi) / angle_rad)));
    std::vector<char> taken(static_cast<std::size_t>(n * n), 0);
    std::vector<Vec3> kept;
    for (std::size_t i = 0; i < raw.size(); ++i) {
        const Vec3 d = (raw[i] - centre).normalized();
        const int band = std::clamp(static_cast<int>((d.z() + 1.0) * 0.5 * n), 0, n - 1);
        const double lon = std::atan2(d.y(), d.x()) + std::numbers::pi;
        const int sector =
            std::clamp(static_cast<int>(lon / (2.0 * std::numbers::pi) * n), 0, n - 1);
        char& t = taken[static_cast<std::size_t>(band * n + sector)];
        if (t) continue;
        t = 1;
        if (i + 1 < raw.size()) kept.push_back(raw[i + 1]);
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

std::string microtesla(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.1f uT", v);
    return buf;
}

// The one refusal for samples that do not go round the sphere far enough, whatever the fit
// stage that finds it: how much is covered and which body axes never met the field.
std::string coverageRefusal(const SphereCoverage& coverage, double need_percent,
                            const std::string& what) {
    std::string why = what + ": the samples cover " + percent(coverage.percentHit()) +
                      " of the sphere (need " + percent(need_percent) + ")";
    for (const auto& g : coverage.missingAxes("the earth's field")) why += "; " + g;
    return why + ": turn the board through all orientations";
}

// The centre of the sphere through the samples by the algebraic fit |m|^2 = 2 c.m + k (linear
// least squares): good enough for telling directions before the ellipsoid is known, and unlike
// the centroid it does not move toward the samples of a partial sphere.
Vec3 algebraicSphereCentre(const std::vector<Vec3>& raw, const Vec3& centroid) {
    Eigen::MatrixXd a(raw.size(), 4);
    Eigen::VectorXd rhs(raw.size());
    for (std::size_t i = 0; i < raw.size(); ++i) {
        const Vec3 x = raw[i] - centroid;  // centred for conditioning
        a.row(static_cast<Eigen::Index>(i)) << 2.0 * x.x(), 2.0 * x.y(), 2.0 * x.z(), 1.0;
        rhs(static_cast<Eigen::Index>(i)) = x.squaredNorm();
    }
    const Vec3 c = a.colPivHouseholderQr().solve(rhs).head<3>();
    return c.allFinite() ? Vec3(centroid + c) : centroid;
}

// Before any fit: what kind of incomplete data this is, in the user's terms (throws).
//   static       the cloud is a point: the field hardly changed;
//   one axis     the cloud is a ring: the field traced a circle about one body axis;
//   partial      the directions from the sphere's centre cover too little of the sphere.
void refuseIncompleteData(const std::vector<Vec3>& raw, const Vec3& centroid,
                          const MagnetometerFitOptions& o) {
    Eigen::Matrix3d spread = Eigen::Matrix3d::Zero();
    for (const Vec3& m : raw) spread += (m - centroid) * (m - centroid).transpose();
    spread /= static_cast<double>(raw.size());
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> pca(spread);  // ascending
    const Vec3 sd = pca.eigenvalues().cwiseMax(0.0).cwiseSqrt();
    // A sphere of radius R has R / sqrt(3) along every axis: 5 uT is a tenth of that for the
    // weakest earth field.
    constexpr double kMinSpread_uT = 5.0;
    if (sd(2) < kMinSpread_uT)
        throw CalibrationRefused("the board was not turned: the field changed by " +
                                 microtesla(sd(2)) +
                                 " at most (1 sigma); turn it through all orientations");
    std::string diagnosis = "too little of the field's sphere";
    if (sd(0) < kMinSpread_uT) {
        // Flat: a ring (one axis) or a shallow cap. A ring's samples lie on a circle in the
        // plane of the two wide axes (algebraic circle fit, residual under 10 % of its radius);
        // a cap's fill the disc (25-35 % on 45-deg caps of a tumble).
        const Vec3 u = pca.eigenvectors().col(2), v = pca.eigenvectors().col(1);
        Eigen::MatrixXd a(raw.size(), 3);
        Eigen::VectorXd rhs(raw.size());
        for (std::size_t i = 0; i < raw.size(); ++i) {
            const double x = (raw[i] - centroid).dot(u), y = (raw[i] - centroid).dot(v);
            a.row(static_cast<Eigen::Index>(i)) << 2.0 * x, 2.0 * y, 1.0;
            rhs(static_cast<Eigen::Index>(i)) = x * x + y * y;
        }
        const Eigen::Vector3d c = a.colPivHouseholderQr().solve(rhs);
        const double radius = std::sqrt(std::max(0.0, c(2) + c(0) * c(0) + c(1) * c(1)));
        double sum2 = 0.0;
        for (const Vec3& m : raw)
            sum2 += std::pow(
                std::hypot((m - centroid).dot(u) - c(0), (m - centroid).dot(v) - c(1)) - radius, 2);
        if (radius > kMinSpread_uT &&
            std::sqrt(sum2 / static_cast<double>(raw.size())) < 0.1 * radius) {
            Eigen::Index k = 0;
            pca.eigenvectors().col(0).cwiseAbs().maxCoeff(&k);
            diagnosis = std::string(
                            "the field moved along one circle only, the board turned "
                            "about one axis only (about the body's ") +
                        "XYZ"[k] + " axis)";
        }
    }
    const Vec3 centre = algebraicSphereCentre(raw, centroid);
    std::vector<Vec3> directions;
    directions.reserve(raw.size());
    for (const Vec3& m : raw) directions.push_back((m - centre).normalized());
    const SphereCoverage coverage = sphereCoverage(directions);
    if (diagnosis != "too little of the field's sphere" ||
        coverage.percentHit() < o.min_coverage_percent)
        throw CalibrationRefused(coverageRefusal(coverage, o.min_coverage_percent, diagnosis));
}

// One robust ellipsoid problem (the residual and loss of the header) over `points`. The
// parameters live here, so the object stays where it was made.
class EllipsoidProblem {
  public:
    EllipsoidProblem(const std::vector<Vec3>& points, const std::array<double, 6>& w,
                     const std::array<double, 3>& b, double huber_delta)
        : w_(w), b_(b) {
        for (const Vec3& m : points)
            blocks_.push_back(problem_.AddResidualBlock(
                new ceres::AutoDiffCostFunction<SphereResidual, 1, 6, 3>(new SphereResidual(m)),
                new ceres::HuberLoss(huber_delta), w_.data(), b_.data()));
    }
    EllipsoidProblem(const EllipsoidProblem&) = delete;
    EllipsoidProblem& operator=(const EllipsoidProblem&) = delete;

    // True when Ceres converged to a usable solution.
    bool solve(int max_iterations) {
        ceres::Solver::Options options;
        options.linear_solver_type = ceres::DENSE_QR;
        options.max_num_iterations = max_iterations;
        options.function_tolerance = 1e-12;
        options.parameter_tolerance = 1e-12;
        options.num_threads = 1;
        ceres::Solver::Summary summary;
        ceres::Solve(options, &problem_, &summary);
        return summary.IsSolutionUsable() && summary.termination_type != ceres::NO_CONVERGENCE;
    }
    void remove(std::size_t i) { problem_.RemoveResidualBlock(blocks_[i]); }
    Eigen::Matrix3d w() const { return symmetric(w_.data()); }
    Vec3 b() const { return {b_[0], b_[1], b_[2]}; }
    const std::array<double, 6>& wParameters() const { return w_; }
    const std::array<double, 3>& bParameters() const { return b_; }
    ceres::Problem& problem() { return problem_; }
    std::optional<Eigen::MatrixXd> covariance(double residual_variance) {
        return scaledCovariance(problem_, {w_.data(), b_.data()}, residual_variance);
    }

  private:
    std::array<double, 6> w_;
    std::array<double, 3> b_;
    ceres::Problem problem_;
    std::vector<ceres::ResidualBlockId> blocks_;
};

using Parameters = Eigen::Matrix<double, 9, 1>;  // w' (6), b (3)

Parameters parametersOf(const EllipsoidProblem& e) {
    Parameters p;
    for (int k = 0; k < 6; ++k) p(k) = e.wParameters()[static_cast<std::size_t>(k)];
    for (int k = 0; k < 3; ++k) p(6 + k) = e.bParameters()[static_cast<std::size_t>(k)];
    return p;
}

struct Bootstrap {
    Parameters mean = Parameters::Zero();
    Eigen::Matrix<double, 9, 9> covariance = Eigen::Matrix<double, 9, 9>::Zero();
    int runs = 0;
};

// Parametric bootstrap (Efron and Tibshirani, "An Introduction to the Bootstrap", 1993,
// sec. 6.5 and 10.6): the fitted ellipsoid is sampled again at the fit set's own directions
// with the fit's own noise (isotropic in the raw frame, sigma = RMS residual x field), and
// fitted again from the fit, `runs` times. Deterministic (a fixed seed), so a fit repeats.
Bootstrap bootstrapEllipsoid(const std::vector<Vec3>& fit_set, const EllipsoidProblem& fitted,
                             double noise_uT, int runs, double huber_delta) {
    const Eigen::Matrix3d w = fitted.w(), w_inverse = w.inverse();
    const Vec3 b = fitted.b();
    std::vector<Vec3> on_surface;
    on_surface.reserve(fit_set.size());
    for (const Vec3& m : fit_set) on_surface.push_back(b + w_inverse * (w * (m - b)).normalized());
    std::mt19937_64 rng(0x6d61676eULL);
    std::normal_distribution<double> normal(0.0, noise_uT);
    std::vector<Parameters> refits;
    std::vector<Vec3> resampled(on_surface.size());
    for (int run = 0; run < runs; ++run) {
        for (std::size_t i = 0; i < on_surface.size(); ++i)
            resampled[i] = on_surface[i] + Vec3(normal(rng), normal(rng), normal(rng));
        EllipsoidProblem again(resampled, fitted.wParameters(), fitted.bParameters(), huber_delta);
        if (again.solve(50)) refits.push_back(parametersOf(again));
    }
    Bootstrap out;
    out.runs = static_cast<int>(refits.size());
    if (out.runs < 2) return out;
    for (const Parameters& p : refits) out.mean += p / out.runs;
    for (const Parameters& p : refits)
        out.covariance += (p - out.mean) * (p - out.mean).transpose() / (out.runs - 1);
    return out;
}

// Readings far off the field's sphere: a glitch on the line, a reading taken as a motor
// started. One of 2000 uT in a tumble set the centroid, the principal axes and MotionCal's
// variance by itself ("the samples cover 5.0 %"). Distances from the component-wise median (a
// robust centre: near the sphere's centre unless the coverage is one-sided, and then still
// within the covered part) against their median D; a reading beyond 5 D is no calibration's
// error (from a point of a covered cap, a reading of the cap is within its chord, under 3 D).
// The centre and D are taken over the places the readings visit (one per 1 uT cell), not the
// readings: a board that lay still for most of the recording put the median on its one pose,
// D at the noise, and the whole tumble "far off" (a review's case: 200 s still, 120 s turned).
// More than a tenth of them is no glitch (a unit mixed up, a sensor failing): refused.
std::vector<Vec3> withoutFarOff(const std::vector<Vec3>& readings, std::size_t& far_off) {
    far_off = 0;
    if (readings.empty()) return readings;
    constexpr double kCell_uT = 1.0;
    std::set<std::array<double, 3>> cells;
    std::vector<Vec3> places;
    for (const Vec3& m : readings) {
        const std::array<double, 3> cell = {std::floor(m.x() / kCell_uT),
                                            std::floor(m.y() / kCell_uT),
                                            std::floor(m.z() / kCell_uT)};
        if (cells.insert(cell).second) places.push_back(m);
    }
    Vec3 centre;
    for (int k = 0; k < 3; ++k) {
        std::vector<double> c;
        c.reserve(places.size());
        for (const Vec3& m : places) c.push_back(m(k));
        centre(k) = median(c);
    }
    std::vector<double> place_distance;
    place_distance.reserve(places.size());
    for (const Vec3& m : places) place_distance.push_back((m - centre).norm());
    const double d = median(place_distance);
    std::vector<double> distance;
    distance.reserve(readings.size());
    for (const Vec3& m : readings) distance.push_back((m - centre).norm());
    constexpr double kFarOffFactor = 5.0, kMaxFarOffShare = 0.1;
    std::vector<Vec3> kept;
    kept.reserve(readings.size());
    std::optional<std::size_t> first;
    for (std::size_t i = 0; i < readings.size(); ++i) {
        if (distance[i] > kFarOffFactor * d) {
            ++far_off;
            if (!first) first = i;
        } else {
            kept.push_back(readings[i]);
        }
    }
    if (static_cast<double>(far_off) > kMaxFarOffShare * static_cast<double>(readings.size()))
        throw CalibrationRefused(
            std::to_string(far_off) + " of " + std::to_string(readings.size()) +
            " magnetometer readings are more than 5 times the cloud's median distance (" +
            microtesla(d) + ") from its median (the first: reading " + std::to_string(*first) +
            ", " + microtesla(distance[*first]) + " away" +
            "): a unit mixed up or a failing sensor, not a calibration's error");
    return kept;
}
}  // namespace

MagnetometerFit fitMagnetometer(const std::vector<Vec3>& readings,
                                const MagnetometerFitOptions& o) {
    for (std::size_t i = 0; i < readings.size(); ++i)
        if (!readings[i].allFinite())
            throw CalibrationRefused("magnetometer sample " + std::to_string(i) + " is not finite");
    std::size_t far_off = 0;
    const std::vector<Vec3> raw = withoutFarOff(readings, far_off);
    if (raw.size() < o.min_samples)
        throw CalibrationRefused("too few magnetometer samples: " + std::to_string(raw.size()) +
                                 " (need " + std::to_string(o.min_samples) + ")");
    Vec3 centre = Vec3::Zero();
    for (const Vec3& m : raw) centre += m;
    centre /= static_cast<double>(raw.size());
    refuseIncompleteData(raw, centre, o);

    const std::vector<Vec3> kept = thin(raw, centre, o.thinning_angle_rad);
    std::size_t rejected = 0;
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

    // The coverage in the words of the refusal, from the raw directions about the sphere's
    // algebraic centre: for when the ellipsoid cannot be found at all.
    auto undetermined = [&] {
        const Vec3 c = algebraicSphereCentre(raw, centre);
        std::vector<Vec3> directions;
        for (const Vec3& m : raw) directions.push_back((m - c).normalized());
        return CalibrationRefused(coverageRefusal(sphereCoverage(directions),
                                                  o.min_coverage_percent,
                                                  "the samples do not determine the ellipsoid"));
    };
    double radius = 0.0;
    for (const Vec3& m : fit_set) radius += (m - centre).norm();
    radius /= static_cast<double>(fit_set.size());
    EllipsoidProblem ellipsoid(fit_set, {1.0 / radius, 1.0 / radius, 1.0 / radius, 0.0, 0.0, 0.0},
                               {centre.x(), centre.y(), centre.z()}, o.huber_delta);
    if (!ellipsoid.solve(kMaxIterations)) throw undetermined();
    // Outliers (a spike, a sample taken next to a magnet): the Huber loss only bounds their
    // pull, so samples beyond max(5 robust sigmas, 2 % of the field) go and the fit is redone.
    // Robust sigma = 1.4826 median |r| (the MAD of a normal distribution).
    {
        const Eigen::Matrix3d w_first = ellipsoid.w();
        const Vec3 b_first = ellipsoid.b();
        std::vector<double> abs_r(fit_set.size());
        for (std::size_t i = 0; i < fit_set.size(); ++i)
            abs_r[i] = std::abs((w_first * (fit_set[i] - b_first)).norm() - 1.0);
        const double outlier_limit = std::max(5.0 * 1.4826 * median(abs_r), 0.02);
        std::vector<Vec3> inliers;
        for (std::size_t i = 0; i < fit_set.size(); ++i) {
            if (abs_r[i] <= outlier_limit) {
                inliers.push_back(fit_set[i]);
            } else {
                ellipsoid.remove(i);
                ++rejected;
            }
        }
        if (rejected > 0) {
            fit_set = std::move(inliers);
            if (!ellipsoid.solve(kMaxIterations)) throw undetermined();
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

    Eigen::Matrix3d w_fit = ellipsoid.w();
    Vec3 b_fit = ellipsoid.b();
    auto positiveDefinite = [](const Eigen::Matrix3d& w) {
        return w.determinant() > 0.0 &&
               Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(w).eigenvalues().minCoeff() > 0.0;
    };
    if (!positiveDefinite(w_fit))
        throw CalibrationRefused(
            "the fitted soft-iron matrix is not positive definite: the data do not "
            "describe an ellipsoid");

    // Covariance of (w', b), scaled by the residual variance s^2 = sum r^2 / (n - 9); the
    // Huber loss leaves inliers unweighted, so the unit-variance covariance is scaled by s^2.
    const double rms_first = rmsResidual(fit_set, w_fit, b_fit);
    const double dof = std::max(1.0, static_cast<double>(fit_set.size()) - 9.0);
    const double s2 = rms_first * rms_first * static_cast<double>(fit_set.size()) / dof;
    std::optional<Eigen::MatrixXd> joint = ellipsoid.covariance(s2);

    // Where the samples leave part of the sphere empty, the covariance is neither the spread
    // nor the bias: the centre and the shape trade along the covered part's axis, and the
    // noise, entering inside the norm, biases the fit along it in proportion to its variance
    // (0.2 uT, 3 of the covariance's sigmas, on a hemisphere at 0.3 uT of noise; 8 % of fits
    // at 25-40 % coverage had the truth within 3 sigma). The bootstrap measures both: the
    // estimate is corrected by its bias (2 theta - mean theta*) and the sigma is the larger of
    // the two.
    const double covered = [&] {
        std::vector<Vec3> directions;
        for (const Vec3& m : fit_set) directions.push_back((w_fit * (m - b_fit)).normalized());
        return sphereCoverage(directions).percentHit();
    }();
    std::string uncertainty = "covariance";
    if (covered < o.bootstrap_below_coverage_percent && o.bootstrap_runs >= 2) {
        const double noise_uT = rms_first * std::cbrt(1.0 / w_fit.determinant());
        const Bootstrap boot =
            bootstrapEllipsoid(fit_set, ellipsoid, noise_uT, o.bootstrap_runs, o.huber_delta);
        if (boot.runs >= 2) {
            const Parameters corrected = 2.0 * parametersOf(ellipsoid) - boot.mean;
            const Eigen::Matrix3d w_corrected = symmetric(corrected.data());
            if (positiveDefinite(w_corrected)) {
                w_fit = w_corrected;
                b_fit = corrected.tail<3>();
            }
            // The correction is first order: what it leaves grows with its own size, so the
            // correction's square joins the variance, as does its sampling spread over the
            // runs.
            const Parameters bias = boot.mean - parametersOf(ellipsoid);
            Eigen::MatrixXd c = boot.covariance * (1.0 + 1.0 / boot.runs);
            c.diagonal() += bias.cwiseAbs2();
            if (joint) c = c.cwiseMax(*joint);
            joint = c;
            uncertainty = "bootstrap (" + std::to_string(boot.runs) + " runs, bias-corrected)";
        }
    }

    const double field = std::cbrt(1.0 / w_fit.determinant());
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
    const double rms_fit = rmsResidual(fit_set, w_fit, b_fit);
    if (joint) {
        const Eigen::Matrix<double, 6, 6> cw = joint->topLeftCorner<6, 6>();
        const Eigen::Matrix3d cb = joint->bottomRightCorner<3, 3>();
        c.hard_iron_sigma_uT = cb.diagonal().cwiseMax(0.0).cwiseSqrt();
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
    q.condition_number = scaledConditionNumber(ellipsoid.problem());
    q.uncertainty = uncertainty;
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
    q.samples_in = readings.size();
    q.samples_far_off = far_off;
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
    if (q.coverage_percent < o.min_coverage_percent)
        throw CalibrationRefused(
            coverageRefusal(coverage, o.min_coverage_percent, "too little of the field's sphere"));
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
