// SPDX-License-Identifier: GPL-3.0-or-later
#include "imuwb/calib/mounting_alignment.h"

#include "fit_statistics.h"

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

namespace imuwb::calib {

namespace {
constexpr double kMinPairRate_radps = 0.05;

Eigen::Matrix3d skew(const Vec3& v) {
    Eigen::Matrix3d m;
    m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
    return m;
}
}  // namespace

std::variant<MountingAlignment, std::string> estimateMounting(const RateSeries& board,
                                                              const RateSeries& reference,
                                                              const ClockAlignment& clock) {
    std::vector<Vec3> b, r;
    for (std::size_t k = 0; k < reference.t_s.size(); ++k) {
        // The board time of the reference's sample: invert t_ref = t_b + offset + drift (t_b - t0).
        const double t_b =
            (reference.t_s[k] - clock.offset_s + clock.drift * clock.t0_s) / (1.0 + clock.drift);
        const auto wb = rateAt(board, t_b);
        if (!wb || reference.rate_radps[k].norm() < kMinPairRate_radps) continue;
        b.push_back(*wb);
        r.push_back(reference.rate_radps[k]);
    }
    if (b.size() < 50)
        return "only " + std::to_string(b.size()) +
               " moments with both devices turning faster than 0.05 rad/s: turn them together "
               "about at least two axes";
    Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
    for (const Vec3& v : r) scatter += v * v.transpose();
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(scatter);
    const double ratio = eig.eigenvalues()(1) / eig.eigenvalues()(2);
    if (!(ratio >= kMinSecondAxis)) {
        char why[200];
        std::snprintf(why, sizeof why,
                      "the motion turned about one axis only (second axis %.1f %% of the first, "
                      "at least %.0f %% needed): the mounting about that axis cannot be seen; "
                      "turn the devices about a second axis too",
                      100.0 * ratio, 100.0 * kMinSecondAxis);
        return std::string(why);
    }
    std::vector<double> w(b.size(), 1.0);
    Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
    std::vector<double> residual(b.size());
    for (int pass = 0; pass < 4; ++pass) {
        Eigen::Matrix3d B = Eigen::Matrix3d::Zero();
        for (std::size_t k = 0; k < b.size(); ++k) B += w[k] * b[k] * r[k].transpose();
        const Eigen::JacobiSVD<Eigen::Matrix3d> svd(B, Eigen::ComputeFullU | Eigen::ComputeFullV);
        const double d = svd.matrixU().determinant() * svd.matrixV().determinant();
        R = svd.matrixU() * Eigen::Vector3d(1.0, 1.0, d).asDiagonal() * svd.matrixV().transpose();
        for (std::size_t k = 0; k < b.size(); ++k) residual[k] = (b[k] - R * r[k]).norm();
        const double huber = 3.0 * std::max(median(residual), 1e-9);
        for (std::size_t k = 0; k < b.size(); ++k)
            w[k] = residual[k] <= huber ? 1.0 : huber / residual[k];
    }
    MountingAlignment m;
    m.reference_to_board = Quat(R).normalized();
    m.pairs = b.size();
    m.excitation_ratio = ratio;
    double rss = 0.0, wsum = 0.0;
    Eigen::Matrix3d information = Eigen::Matrix3d::Zero();
    for (std::size_t k = 0; k < b.size(); ++k) {
        rss += w[k] * residual[k] * residual[k];
        wsum += w[k];
        const Eigen::Matrix3d s = skew(R * r[k]);
        information += w[k] * s.transpose() * s;
    }
    m.residual_rms_radps = std::sqrt(rss / wsum);
    const double sigma2 = rss / std::max(1.0, 3.0 * wsum - 3.0);
    m.sigma_rad = (sigma2 * information.inverse()).diagonal().cwiseSqrt();
    return m;
}

std::variant<ReferenceAlignment, std::string> alignReference(const RateSeries& board,
                                                             const RateSeries& reference,
                                                             const ClockAlignmentOptions& options) {
    ReferenceAlignment out;
    std::optional<Quat> mounting;
    for (int pass = 0; pass < 2; ++pass) {
        auto clock = estimateClockAlignment(board, reference, options, mounting);
        if (auto* why = std::get_if<std::string>(&clock)) return "clock: " + *why;
        out.clock = std::get<ClockAlignment>(clock);
        auto m = estimateMounting(board, reference, out.clock);
        if (auto* why = std::get_if<std::string>(&m)) return "mounting: " + *why;
        out.mounting = std::get<MountingAlignment>(m);
        mounting = out.mounting.reference_to_board;
    }
    return out;
}

std::variant<HeadingOffset, std::string> estimateHeadingOffset(const std::vector<Quat>& qb,
                                                               const std::vector<Quat>& qr,
                                                               const Quat& reference_to_board) {
    const std::size_t n = std::min(qb.size(), qr.size());
    double s = 0.0, c = 0.0;
    std::vector<double> yaws;
    for (std::size_t k = 0; k < n; ++k) {
        if (isMissing(qb[k]) || isMissing(qr[k])) continue;
        const Quat h = qr[k] * reference_to_board.conjugate() * qb[k].conjugate();
        const double yaw = eulerFromQuat(h).yaw_rad;
        yaws.push_back(yaw);
        s += std::sin(yaw);
        c += std::cos(yaw);
    }
    if (yaws.empty()) return std::string("no instant with both attitudes");
    HeadingOffset out;
    out.samples = yaws.size();
    out.offset_rad = std::atan2(s, c);
    double spread = 0.0;
    for (const double y : yaws) {
        const double d = std::remainder(y - out.offset_rad, 2.0 * std::numbers::pi);
        spread += d * d;
    }
    // The standard error of the circular mean, as if the samples were independent (they are
    // not: consecutive attitudes share their errors, so this is a lower bound).
    out.sigma_rad = std::sqrt(spread / static_cast<double>(yaws.size())) /
                    std::sqrt(static_cast<double>(yaws.size()));
    return out;
}

Quat alignedReference(const Quat& qr, const Quat& reference_to_board, double heading_offset_rad) {
    const Quat un_heading(Eigen::AngleAxisd(-heading_offset_rad, Vec3::UnitZ()));
    return (un_heading * qr * reference_to_board.conjugate()).normalized();
}

}  // namespace imuwb::calib
