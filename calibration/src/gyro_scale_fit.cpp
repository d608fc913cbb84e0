// SPDX-License-Identifier: GPL-3.0-or-later
#include "imuwb/calib/gyro_scale_fit.h"

#include <ceres/ceres.h>
#include <ceres/rotation.h>

#include <array>
#include <cmath>
#include <numbers>

#include "fit_statistics.h"

namespace imuwb::calib {

namespace {

constexpr double kDegPerRad = 180.0 / std::numbers::pi;

// One transition between still poses: the raw rates less the bias, with their intervals.
struct Transition {
    std::vector<Vec3> rate_radps;
    std::vector<double> dt_s;
    Vec3 u_from, u_to;  // calibrated gravity directions
};

struct TransitionResidual {
    explicit TransitionResidual(const Transition* t) : t_(t) {}
    template <class T>
    bool operator()(const T* k, const T* m, T* r) const {
        T q[4] = {T(1.0), T(0.0), T(0.0), T(0.0)};
        for (std::size_t s = 0; s < t_->dt_s.size(); ++s) {
            const Vec3& w = t_->rate_radps[s];
            const T x = k[0] * w.x(), y = k[1] * w.y(), z = k[2] * w.z();
            const T dt(t_->dt_s[s]);
            const T angle[3] = {(x + m[0] * y + m[1] * z) * dt, (m[2] * x + y + m[3] * z) * dt,
                                (m[4] * x + m[5] * y + z) * dt};
            T dq[4], next[4];
            ceres::AngleAxisToQuaternion(angle, dq);
            ceres::QuaternionProduct(q, dq, next);
            std::copy(next, next + 4, q);
        }
        // R^T u_from: rotate by the conjugate (QuaternionRotatePoint normalises).
        const T qc[4] = {q[0], -q[1], -q[2], -q[3]};
        const T u[3] = {T(t_->u_from.x()), T(t_->u_from.y()), T(t_->u_from.z())};
        T p[3];
        ceres::QuaternionRotatePoint(qc, u, p);
        for (int i = 0; i < 3; ++i) r[i] = p[i] - T(t_->u_to(i));
        return true;
    }
    const Transition* t_;
};

}  // namespace

GyroScaleFit fitGyroScale(const std::vector<ImuSample>& samples,
                          const std::vector<StillInterval>& still,
                          const AccelerometerCalibration& accelerometer,
                          const GyroScaleFitOptions& o) {
    const Eigen::Matrix3d acc_correction = accelerometer.correctionMatrix();
    auto gravityDirection = [&](const StillInterval& iv) -> Vec3 {
        return (acc_correction * (iv.mean_acc_mps2 - accelerometer.bias_mps2)).normalized();
    };
    std::vector<Transition> transitions;
    Vec3 rotation = Vec3::Zero();
    for (std::size_t i = 0; i + 1 < still.size(); ++i) {
        const StillInterval& a = still[i];
        const StillInterval& b = still[i + 1];
        if (b.t_begin_s - a.t_end_s > o.max_motion_s) continue;
        if (!a.mean_acc_mps2.allFinite() || !a.mean_gyro_radps.allFinite() ||
            !b.mean_acc_mps2.allFinite() || !b.mean_gyro_radps.allFinite())
            throw CalibrationRefused("still pose " + std::to_string(i) +
                                     " has a non-finite mean reading");
        Transition t;
        t.u_from = gravityDirection(a);
        t.u_to = gravityDirection(b);
        const Vec3 bias = 0.5 * (a.mean_gyro_radps + b.mean_gyro_radps);
        // From the middle of one pose to the middle of the next, so that no part of the motion
        // is cut off by where the still detector put the ends.
        const std::size_t from = (a.first + a.last) / 2, to = (b.first + b.last) / 2;
        for (std::size_t s = from + 1; s <= to; ++s) {
            if (!samples[s].gyro_radps.allFinite())
                throw CalibrationRefused("sample " + std::to_string(s) +
                                         " has a non-finite gyro reading");
            const Vec3 w = samples[s].gyro_radps - bias;
            const double dt = samples[s].t_s - samples[s - 1].t_s;
            t.rate_radps.push_back(w);
            t.dt_s.push_back(dt);
            rotation += (w * dt).cwiseAbs();
        }
        transitions.push_back(std::move(t));
    }
    if (transitions.size() < o.min_transitions)
        throw CalibrationRefused("only " + std::to_string(transitions.size()) +
                                 " turns between still poses (need " +
                                 std::to_string(o.min_transitions) +
                                 "): hold the board still, turn it, hold it still again");
    for (int axis = 0; axis < 3; ++axis)
        if (rotation(axis) < o.min_rotation_per_axis_rad)
            throw CalibrationRefused(std::string("no rotation about the ") + "XYZ"[axis] +
                                     " axis between still poses (" +
                                     std::to_string(rotation(axis) * kDegPerRad).substr(0, 5) +
                                     " deg in all): turn the board about its " + "XYZ"[axis] +
                                     " axis between poses");

    std::array<double, 3> k = {1.0, 1.0, 1.0};
    std::array<double, 6> m{};
    ceres::Problem problem;
    std::vector<ceres::ResidualBlockId> ids;
    for (const Transition& t : transitions)
        ids.push_back(
            problem.AddResidualBlock(new ceres::AutoDiffCostFunction<TransitionResidual, 3, 3, 6>(
                                         new TransitionResidual(&t)),
                                     new ceres::HuberLoss(o.huber_delta_rad), k.data(), m.data()));
    auto rmsResidualDeg = [&]() {
        double sum = 0.0;
        for (const ceres::ResidualBlockId id : ids) {
            double r[3];
            problem.EvaluateResidualBlock(id, false, nullptr, r, nullptr);
            sum += r[0] * r[0] + r[1] * r[1] + r[2] * r[2];
        }
        return std::sqrt(sum / static_cast<double>(ids.size())) * kDegPerRad;
    };
    GyroScaleFit out;
    out.quality.residual_uncalibrated_deg = rmsResidualDeg();

    ceres::Solver::Options options;
    options.linear_solver_type = ceres::DENSE_QR;
    options.max_num_iterations = 100;
    options.function_tolerance = 1e-14;
    options.parameter_tolerance = 1e-14;
    ceres::Solver::Summary summary;
    ceres::Solve(options, &problem, &summary);
    if (!summary.IsSolutionUsable())
        throw CalibrationRefused("the gyro scale fit did not converge: " + summary.message);

    GyroScaleQuality& q = out.quality;
    q.transitions = transitions.size();
    q.residual_rms_deg = rmsResidualDeg();
    q.condition_number = scaledConditionNumber(problem);
    q.rotation_per_axis_deg = rotation * kDegPerRad;
    const double n = 3.0 * static_cast<double>(transitions.size());
    const double rad = q.residual_rms_deg / kDegPerRad;
    const double s2 = rad * rad * n / std::max(1.0, n - 9.0);
    out.scale = Vec3(k[0], k[1], k[2]);
    out.misalignment_rad = Vec6(m.data());
    if (const auto c = scaledCovariance(problem, {k.data(), m.data()}, s2)) {
        const Eigen::VectorXd sd = c->diagonal().cwiseMax(0.0).cwiseSqrt();
        out.scale_sigma = sd.head<3>();
        out.misalignment_sigma_rad = sd.tail<6>();
    }
    return out;
}

}  // namespace imuwb::calib
