// SPDX-License-Identifier: GPL-3.0-or-later
#include "imuwb/calib/thermal_fit.h"

#include <ceres/ceres.h>

#include <cmath>
#include <cstdio>
#include <map>
#include <optional>

#include "fit_statistics.h"
#include "imuwb/calib/still_detection.h"

namespace imuwb::calib {

namespace {

struct Bin {
    double t_C = 0.0;
    Vec3 gyro = Vec3::Zero(), acc = Vec3::Zero();
    double count = 0.0;
};

// One bin's mean against the polynomial with N coefficients in d = T - T_ref, weighted by
// sqrt(count).
template <int N>
struct PolynomialResidual {
    PolynomialResidual(double d, double y, double weight) : d_(d), y_(y), w_(weight) {}
    template <class T>
    bool operator()(const T* c, T* r) const {
        T value = T(0.0), power = T(1.0);
        for (int k = 0; k < N; ++k) {
            value += c[k] * power;
            power *= T(d_);
        }
        r[0] = T(w_) * (value - T(y_));
        return true;
    }
    double d_, y_, w_;
};

struct OrderFit {
    std::array<double, 4> c{};
    double rss = 0.0;
    std::optional<Eigen::MatrixXd> covariance;  // unit-variance, of the N coefficients
};

template <int N>
OrderFit fitOrder(const std::vector<Bin>& bins, double reference_C, int axis, bool gyro) {
    double total = 0.0;
    for (const Bin& b : bins) total += b.count;
    const double n = static_cast<double>(bins.size());
    OrderFit out;
    ceres::Problem problem;
    for (const Bin& b : bins)
        problem.AddResidualBlock(
            new ceres::AutoDiffCostFunction<PolynomialResidual<N>, 1, N>(
                new PolynomialResidual<N>(b.t_C - reference_C, gyro ? b.gyro(axis) : b.acc(axis),
                                          std::sqrt(b.count / total * n))),
            nullptr, out.c.data());
    ceres::Solver::Options options;
    options.linear_solver_type = ceres::DENSE_QR;
    options.function_tolerance = 1e-16;
    options.parameter_tolerance = 1e-16;
    ceres::Solver::Summary summary;
    ceres::Solve(options, &problem, &summary);
    out.rss = 2.0 * summary.final_cost;
    out.covariance = scaledCovariance(problem, {out.c.data()}, 1.0);
    return out;
}

struct AxisFit {
    ThermalPolynomial polynomial;
    ThermalAxisQuality quality;
};

// Every order 0..3, the one with the lowest AIC = n ln(RSS/n) + 2 (order + 1) kept.
AxisFit fitAxis(const std::vector<Bin>& bins, double reference_C, int axis, bool gyro) {
    const double n = static_cast<double>(bins.size());
    double total = 0.0;
    for (const Bin& b : bins) total += b.count;
    AxisFit best;
    double best_aic = std::numeric_limits<double>::infinity();
    for (int order = 0; order <= 3; ++order) {
        const OrderFit f = order == 0   ? fitOrder<1>(bins, reference_C, axis, gyro)
                           : order == 1 ? fitOrder<2>(bins, reference_C, axis, gyro)
                           : order == 2 ? fitOrder<3>(bins, reference_C, axis, gyro)
                                        : fitOrder<4>(bins, reference_C, axis, gyro);
        const std::array<double, 4>& c = f.c;
        const double rss = f.rss;
        const double aic = n * std::log(std::max(rss, 1e-300) / n) + 2.0 * (order + 1);
        best.quality.aic[static_cast<std::size_t>(order)] = aic;
        if (aic >= best_aic) continue;
        best_aic = aic;
        best.polynomial.order = order;
        best.polynomial.coefficients = Eigen::Vector4d(c[0], c[1], c[2], c[3]);
        best.polynomial.sigma.setZero();
        best.quality.residual_rms = std::sqrt(rss / n);
        const double s2 = rss / std::max(1.0, n - (order + 1));
        if (f.covariance)
            for (int k = 0; k <= order; ++k)
                best.polynomial.sigma(k) = std::sqrt(std::max(0.0, s2 * (*f.covariance)(k, k)));
    }
    if (!gyro) {  // the change from T_ref: the constant belongs to the six-pose fit
        best.polynomial.coefficients(0) = 0.0;
        best.polynomial.sigma(0) = 0.0;
    }
    return best;
}

std::string kelvin(double v) {
    char text[32];
    std::snprintf(text, sizeof text, "%.1f K", v);
    return text;
}

}  // namespace

ThermalFit fitThermal(const std::vector<ImuSample>& samples, const ThermalFitOptions& o) {
    ThermalFit out;
    out.quality.samples_in = samples.size();
    std::size_t with_temperature = 0;
    for (const ImuSample& s : samples) with_temperature += s.hasTemperature();
    if (with_temperature == 0)
        throw CalibrationRefused(
            "the session has no temperature (column temp_C): record a board that reports it");
    // Stillness from the accelerometer alone: a warming gyro's bias moves, and its rate is
    // what is being measured.
    StillDetectionOptions still_options;
    still_options.max_rate_departure_radps = std::numeric_limits<double>::infinity();
    // A heater's current moves the field too: no field test either.
    still_options.max_field_turn_radps = 0.0;
    const std::vector<StillInterval> still = detectStillIntervals(samples, still_options);
    if (still.empty())
        throw CalibrationRefused(
            "no still stretch found: the thermal calibration needs the board still (in one "
            "orientation) while it warms");
    const Vec3 first_down = still.front().mean_acc_mps2.normalized();
    std::map<long, Bin> by_temperature;
    for (const StillInterval& iv : still) {
        const double c = std::clamp(iv.mean_acc_mps2.normalized().dot(first_down), -1.0, 1.0);
        if (std::acos(c) > o.max_tilt_change_rad)
            throw CalibrationRefused(
                "the board changed orientation during the recording (at " +
                std::to_string(static_cast<int>(iv.t_begin_s)) +
                " s): the accelerometer's thermal fit needs one orientation throughout");
        for (std::size_t k = iv.first; k <= iv.last; ++k) {
            const ImuSample& s = samples[k];
            if (!s.hasTemperature()) continue;
            Bin& b = by_temperature[std::lround(std::floor(s.temp_C / o.bin_K))];
            b.t_C += s.temp_C;
            b.gyro += s.gyro_radps;
            b.acc += s.acc_mps2;
            b.count += 1.0;
            ++out.quality.still_samples;
        }
    }
    std::vector<Bin> bins;
    for (auto& [key, b] : by_temperature) {
        if (b.count < static_cast<double>(o.min_bin_samples)) continue;
        b.t_C /= b.count;
        b.gyro /= b.count;
        b.acc /= b.count;
        bins.push_back(b);
    }
    if (bins.size() < 6)
        throw CalibrationRefused("only " + std::to_string(bins.size()) + " temperature bins of " +
                                 kelvin(o.bin_K) + " with " + std::to_string(o.min_bin_samples) +
                                 " still samples or more (need 6)");
    ThermalCalibration& c = out.calibration;
    c.min_C = bins.front().t_C;
    c.max_C = bins.back().t_C;
    out.quality.span_K = c.max_C - c.min_C;
    out.quality.bins = bins.size();
    if (out.quality.span_K < o.min_span_K)
        throw CalibrationRefused("the still samples span only " + kelvin(out.quality.span_K) +
                                 " (" + std::to_string(c.min_C).substr(0, 5) + " to " +
                                 std::to_string(c.max_C).substr(0, 5) + " deg C; need " +
                                 kelvin(o.min_span_K) +
                                 "): let the board warm (or cool) further while it is still");
    c.reference_C = 0.5 * (c.min_C + c.max_C);
    for (int axis = 0; axis < 3; ++axis) {
        const AxisFit g = fitAxis(bins, c.reference_C, axis, true);
        const AxisFit a = fitAxis(bins, c.reference_C, axis, false);
        c.gyro_radps[static_cast<std::size_t>(axis)] = g.polynomial;
        c.accel_mps2[static_cast<std::size_t>(axis)] = a.polynomial;
        out.quality.gyro[static_cast<std::size_t>(axis)] = g.quality;
        out.quality.accel[static_cast<std::size_t>(axis)] = a.quality;
    }
    c.has_gyro = c.has_accel = true;
    return out;
}

}  // namespace imuwb::calib
