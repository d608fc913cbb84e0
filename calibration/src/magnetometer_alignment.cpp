// SPDX-License-Identifier: GPL-3.0-or-later
#include "imuwb/calib/magnetometer_alignment.h"

#include <ceres/ceres.h>
#include <ceres/rotation.h>

#include <cmath>
#include <numbers>
#include <unordered_map>

#include "fit_statistics.h"
#include "imuwb/calib/sphere_coverage.h"

namespace imuwb::calib {

namespace {

constexpr double kDegPerRad = 180.0 / std::numbers::pi;

struct DipResidual {
    DipResidual(const Vec3& down, const Vec3& field_dir) : d_(down), m_(field_dir) {}
    template <class T>
    bool operator()(const T* r, const T* dip, T* res) const {
        const T m[3] = {T(m_.x()), T(m_.y()), T(m_.z())};
        T rm[3];
        ceres::AngleAxisRotatePoint(r, m, rm);
        res[0] = T(d_.x()) * rm[0] + T(d_.y()) * rm[1] + T(d_.z()) * rm[2] - sin(dip[0]);
        return true;
    }
    Vec3 d_, m_;
};

}  // namespace

MagnetometerAlignmentFit fitMagnetometerAlignment(const std::vector<ImuSample>& samples,
                                                  const MagnetometerCalibration& mag,
                                                  const AccelerometerCalibration& acc,
                                                  const MagnetometerAlignmentOptions& o) {
    const Eigen::Matrix3d acc_correction = acc.correctionMatrix();
    const auto field = [&](const ImuSample& s) {
        return Vec3(mag.soft_iron * (s.mag_uT - mag.hard_iron_uT));
    };
    // Beside all_downs (the down of each quasi-static sample): its sample and cell pair, the
    // field recomputed for the few kept (a long session at 1 kHz has millions).
    struct Candidate {
        std::size_t sample;
        int cell;
    };
    std::vector<Candidate> candidates;
    std::unordered_map<int, std::size_t> per_cell;
    std::vector<Vec3> all_downs;
    for (std::size_t index = 0; index < samples.size(); ++index) {
        const ImuSample& s = samples[index];
        if (!s.acc_mps2.allFinite() || !s.mag_uT.allFinite() || !s.gyro_radps.allFinite()) continue;
        // The corrected field of no reading is -soft_iron * hard_iron, not zero.
        if (!s.hasMagnetometerReading()) continue;
        const Vec3 f = acc_correction * (s.acc_mps2 - acc.bias_mps2);
        if (std::abs(f.norm() / o.gravity_mps2 - 1.0) > o.max_acc_norm_error) continue;
        if ((s.gyro_radps - o.gyro_bias_radps).norm() > o.max_rate_radps) continue;
        const Vec3 m = field(s);
        if (m.norm() <= 0.0) continue;
        const Vec3 down = -f.normalized();
        all_downs.push_back(down);
        const int cell = sphereCell(m.normalized()) * SphereCoverage::kCells + sphereCell(down);
        ++per_cell[cell];
        candidates.push_back({index, cell});
    }
    // Each pair of cells keeps samples_per_cell of its samples spread evenly over all of them.
    // The first ones it met were taken before, and they are biased: in a turn that keeps its
    // sense (a tumble does), a sample's noise decides whether it is in a cell yet, so the first
    // samples of every cell had noise along the turn (the alignment came out 1.37 sigma off on
    // average over 30 seeds, with the true hard/soft iron and accelerometer given;
    // docs/calibration.md).
    std::vector<Vec3> downs, fields;
    std::unordered_map<int, std::size_t> seen;
    for (std::size_t j = 0; j < candidates.size(); ++j) {
        const Candidate& c = candidates[j];
        const std::size_t n = per_cell[c.cell], i = seen[c.cell]++;
        const double k = static_cast<double>(std::min(n, o.samples_per_cell));
        // Keeps the samples floor((j + 1/2) n / k), j = 0..k-1; upTo(x): how many lie below x.
        const auto upTo = [&](double i1) {
            return std::clamp(std::ceil(i1 * k / static_cast<double>(n) - 0.5), 0.0, k);
        };
        if (upTo(static_cast<double>(i) + 1.0) == upTo(static_cast<double>(i))) continue;
        downs.push_back(all_downs[j]);
        fields.push_back(field(samples[c.sample]).normalized());
    }
    MagnetometerAlignmentFit out;
    MagnetometerAlignmentQuality& q = out.quality;
    q.samples_in = samples.size();
    q.samples_used = downs.size();
    q.gravity_coverage_pct = sphereCoverage(all_downs).percentHit();
    if (downs.size() < o.min_samples)
        throw CalibrationRefused(
            "only " + std::to_string(downs.size()) +
            " distinct quasi-static attitudes for the magnetometer-to-accelerometer alignment "
            "(need " +
            std::to_string(o.min_samples) + "): turn the board slowly through many attitudes");
    if (q.gravity_coverage_pct < o.min_gravity_coverage_pct) {
        std::string why = "gravity covered only " +
                          std::to_string(static_cast<int>(q.gravity_coverage_pct)) +
                          " % of the sphere (need " +
                          std::to_string(static_cast<int>(o.min_gravity_coverage_pct)) +
                          " %) for the magnetometer-to-accelerometer alignment";
        for (const auto& g : sphereCoverage(all_downs).missingAxes("gravity (down)"))
            why += "; " + g;
        throw CalibrationRefused(why);
    }

    std::array<double, 3> r{};
    double mean_dot = 0.0;
    for (std::size_t i = 0; i < downs.size(); ++i) mean_dot += downs[i].dot(fields[i]);
    double dip = std::asin(std::clamp(mean_dot / static_cast<double>(downs.size()), -1.0, 1.0));
    ceres::Problem problem;
    for (std::size_t i = 0; i < downs.size(); ++i)
        problem.AddResidualBlock(new ceres::AutoDiffCostFunction<DipResidual, 1, 3, 1>(
                                     new DipResidual(downs[i], fields[i])),
                                 new ceres::HuberLoss(o.huber_delta_rad), r.data(), &dip);
    auto rmsDeg = [&]() {
        double sum = 0.0;
        for (std::size_t i = 0; i < downs.size(); ++i) {
            const Vec3 rotated = magnetometerAlignment(Vec3(r[0], r[1], r[2])) * fields[i];
            const double e = downs[i].dot(rotated) - std::sin(dip);
            sum += e * e;
        }
        // d(sin dip) = cos(dip) d(dip): express the residual as an angle.
        return std::sqrt(sum / static_cast<double>(downs.size())) / std::max(0.1, std::cos(dip)) *
               kDegPerRad;
    };
    q.residual_unaligned_rms_deg = rmsDeg();
    ceres::Solver::Options options;
    options.linear_solver_type = ceres::DENSE_QR;
    options.max_num_iterations = 100;
    options.function_tolerance = 1e-14;
    options.parameter_tolerance = 1e-14;
    ceres::Solver::Summary summary;
    ceres::Solve(options, &problem, &summary);
    if (!summary.IsSolutionUsable())
        throw CalibrationRefused("the magnetometer alignment fit did not converge: " +
                                 summary.message);
    q.residual_rms_deg = rmsDeg();
    q.condition_number = scaledConditionNumber(problem);
    q.dip_deg = dip * kDegPerRad;
    const double n = static_cast<double>(downs.size());
    const double e = q.residual_rms_deg / kDegPerRad * std::max(0.1, std::cos(dip));
    const double s2 = e * e * n / std::max(1.0, n - 4.0);
    out.alignment_rad = Vec3(r[0], r[1], r[2]);
    if (const auto c = scaledCovariance(problem, {r.data(), &dip}, s2)) {
        const Eigen::VectorXd sd = c->diagonal().cwiseMax(0.0).cwiseSqrt();
        out.alignment_sigma_rad = sd.head<3>();
        q.dip_sigma_deg = sd(3) * kDegPerRad;
    }
    return out;
}

}  // namespace imuwb::calib
