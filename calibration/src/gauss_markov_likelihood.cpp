// SPDX-License-Identifier: GPL-3.0-or-later
#include "imuwb/calib/gauss_markov_likelihood.h"

#include <ceres/autodiff_first_order_function.h>
#include <ceres/gradient_problem.h>
#include <ceres/gradient_problem_solver.h>

#include <Eigen/Dense>
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <random>
#include <string>

#include "parallel_for.h"

namespace imuwb::calib {

namespace {

// Wilks' chi^2 with one degree of freedom at 95 %.
constexpr double kWilks95 = 3.841458820694124;

// g(x) = x - 2 (1 - e^-x) + (1 - e^-2x) / 2 = sum_k (-1)^k (2 - 2^(k-1)) x^k / k!, k >= 3.
template <class T>
T blockAverageVarianceTerm(const T& x) {
    using std::exp;
    if (x < T(0.1))
        return x * x * x *
               (T(1.0 / 3.0) +
                x * (T(-0.25) +
                     x * (T(7.0 / 60.0) + x * (T(-1.0 / 24.0) +
                                               x * (T(62.0 / 5040.0) + x * T(-126.0 / 40320.0))))));
    return x - T(2.0) * (T(1.0) - exp(-x)) + (T(1.0) - exp(T(-2.0) * x)) / T(2.0);
}

// The negative log-likelihood (header), constants dropped, of the scaled block means y.
template <class T>
T negativeLogLikelihood(const std::vector<double>& y, double block_s, const T& ln_sigma,
                        const T& ln_beta, const T& ln_white, const T& mu) {
    using std::exp;
    using std::expm1;
    using std::log;
    const T sigma2 = exp(T(2.0) * ln_sigma);
    const T x = exp(ln_beta) * T(block_s);
    const T one_minus_phi = -expm1(-x);
    const T phi = T(1.0) - one_minus_phi;
    const T c = one_minus_phi / x;
    const T q11 = -sigma2 * expm1(T(-2.0) * x);
    const T q12 = sigma2 * one_minus_phi * one_minus_phi / x;
    const T q22 = T(2.0) * sigma2 * blockAverageVarianceTerm(x) / (x * x);
    const T r = exp(T(2.0) * ln_white);
    T m(0.0), p = sigma2, nll(0.0);
    for (double yj : y) {
        const T p_bi = phi * c * p + q12;
        const T s = c * c * p + q22 + r;
        const T e = T(yj) - mu - c * m;
        const T k = p_bi / s;
        m = phi * m + k * e;
        p = phi * phi * p + q11 - k * p_bi;
        nll += T(0.5) * (log(s) + e * e / s);
    }
    return nll;
}

// All four parameters free: (ln sigma, ln beta, ln white, mu).
struct FullLikelihood {
    const std::vector<double>* y;
    double block_s;
    template <class T>
    bool operator()(const T* p, T* cost) const {
        *cost = negativeLogLikelihood(*y, block_s, p[0], p[1], p[2], p[3]);
        return true;
    }
};

// ln beta held: (ln sigma, ln white, mu).
struct ProfileLikelihood {
    const std::vector<double>* y;
    double block_s;
    double ln_beta;
    template <class T>
    bool operator()(const T* p, T* cost) const {
        *cost = negativeLogLikelihood(*y, block_s, p[0], T(ln_beta), p[1], p[2]);
        return true;
    }
};

template <class Functor, int N>
double minimise(const Functor& f, double* p) {
    ceres::GradientProblem problem(
        new ceres::AutoDiffFirstOrderFunction<Functor, N>(new Functor(f)));
    ceres::GradientProblemSolver::Options options;
    options.line_search_direction_type = ceres::BFGS;
    options.max_num_iterations = 300;
    // The interval needs the likelihood to about 1e-3; tighter tolerances only make the line
    // search chase rounding.
    options.function_tolerance = 1e-8;
    options.gradient_tolerance = 1e-4;
    options.parameter_tolerance = 1e-8;
    ceres::GradientProblemSolver::Summary summary;
    ceres::Solve(options, problem, p, &summary);
    return std::isfinite(summary.final_cost) ? summary.final_cost : INFINITY;
}

// Block means drawn from the model itself (header: b and I propagated exactly), scaled as the
// fit sees them: the parametric bootstrap's replicates.
std::vector<double> simulateBlocks(std::size_t blocks, double block_s, const double* p,
                                   std::mt19937_64& rng) {
    const double sigma2 = std::exp(2.0 * p[0]), x = std::exp(p[1]) * block_s;
    const double one_minus_phi = -std::expm1(-x), phi = 1.0 - one_minus_phi, c = one_minus_phi / x;
    const double q11 = -sigma2 * std::expm1(-2.0 * x);
    const double q12 = sigma2 * one_minus_phi * one_minus_phi / x;
    const double q22 = 2.0 * sigma2 * blockAverageVarianceTerm(x) / (x * x);
    // Cholesky of [[q11, q12], [q12, q22]].
    const double l11 = std::sqrt(q11), l21 = q12 / l11;
    const double l22 = std::sqrt(std::max(q22 - l21 * l21, 0.0));
    const double white = std::exp(p[2]);
    std::normal_distribution<double> n(0.0, 1.0);
    std::vector<double> y(blocks);
    double b = std::sqrt(sigma2) * n(rng);
    for (double& yj : y) {
        const double z1 = n(rng), z2 = n(rng);
        const double average = c * b + l21 * z1 + l22 * z2;
        b = phi * b + l11 * z1;
        yj = p[3] + average + white * n(rng);
    }
    return y;
}

// FNV-1a over the block means' bits: the bootstrap's seed, the record's own.
std::uint64_t recordSeed(const std::vector<double>& y) {
    std::uint64_t h = 0xcbf29ce484222325ULL;
    for (double v : y) {
        h ^= std::bit_cast<std::uint64_t>(v);
        h *= 0x100000001b3ULL;
    }
    return h;
}

// SplitMix64 (Steele, Lea and Flood, OOPSLA 2014): the seed of replicate r from the record's,
// so that each replicate has its own stream whichever thread fits it.
std::uint64_t replicateSeed(std::uint64_t seed, std::uint64_t r) {
    std::uint64_t z = seed + (r + 1) * 0x9e3779b97f4a7c15ULL;
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
}

// The signed root of the likelihood ratio at the true ln beta, r = sign(beta_hat - beta)
// sqrt(2 (l(beta_hat) - l_profile(beta))), over `replicates` records simulated at `at`: its
// `level` quantile, interpolated at rank level (n + 1) between the sorted values (Hyndman and
// Fan's type 6: a new value from the same law falls beyond it with probability 1 - level, not
// 1 - level + 1/n as beyond the k = level n'th value). `log_bias`: the replicates' mean of
// ln beta_hat - ln beta. `seed` comes from the record (recordSeed): the same record gets the same
// interval, and two records do not share one set of replicates, whose Monte Carlo error would
// then be the same in every interval instead of averaging out over records. The replicates are
// fitted on `threads` threads (parallelFor), each from its own seed: the answer does not depend
// on how many. NaN when too few replicates could be fitted.
double bootstrapSignedRoot(std::size_t blocks, double block_s, const double* at, double level,
                           double ln_beta_min, double ln_beta_max, int replicates,
                           std::uint64_t seed, int threads, double* log_bias) {
    struct Replicate {
        double root = NAN, log_error = NAN;
    };
    std::vector<Replicate> fitted(static_cast<std::size_t>(replicates));
    parallelFor(fitted.size(), threads, kMaxLikelihoodThreads, [&](std::size_t r) {
        std::mt19937_64 rng(replicateSeed(seed, r));
        const std::vector<double> y = simulateBlocks(blocks, block_s, at, rng);
        double full[4] = {at[0], at[1], at[2], at[3]};
        const double nll_full = minimise<FullLikelihood, 4>(FullLikelihood{&y, block_s}, full);
        double nuisance[3] = {at[0], at[2], at[3]};
        const double nll_profile =
            minimise<ProfileLikelihood, 3>(ProfileLikelihood{&y, block_s, at[1]}, nuisance);
        if (!std::isfinite(nll_full) || !std::isfinite(nll_profile)) return;
        const double ratio = std::max(0.0, 2.0 * (nll_profile - std::min(nll_full, nll_profile)));
        fitted[r].root = std::copysign(std::sqrt(ratio), full[1] - at[1]);
        fitted[r].log_error = std::clamp(full[1], ln_beta_min, ln_beta_max) - at[1];
    });
    std::vector<double> roots;
    double log_error_sum = 0.0;
    for (const Replicate& f : fitted) {
        if (std::isnan(f.root)) continue;
        roots.push_back(f.root);
        log_error_sum += f.log_error;
    }
    *log_bias = 0.0;
    constexpr std::size_t kMinReplicates = 20;
    if (roots.size() < kMinReplicates) return NAN;
    *log_bias = log_error_sum / static_cast<double>(roots.size());
    std::sort(roots.begin(), roots.end());
    const double n = static_cast<double>(roots.size());
    const double rank = std::clamp(level * (n + 1.0), 1.0, n);  // 1-based
    const auto below = static_cast<std::size_t>(std::floor(rank));
    const double above_share = rank - static_cast<double>(below);
    const double lower = roots[below - 1];
    return below < roots.size() ? lower + above_share * (roots[below] - lower) : lower;
}

// The observed information at p: the Hessian of the negative log-likelihood by central
// differences of its exact (automatic) gradient.
Eigen::Matrix4d observedInformation(const std::vector<double>& y, double block_s, const double* p) {
    ceres::AutoDiffFirstOrderFunction<FullLikelihood, 4> f(new FullLikelihood{&y, block_s});
    Eigen::Matrix4d hessian;
    for (int i = 0; i < 4; ++i) {
        const double h = 1e-4;
        double plus[4], minus[4], g_plus[4], g_minus[4], cost;
        std::copy(p, p + 4, plus);
        std::copy(p, p + 4, minus);
        plus[i] += h;
        minus[i] -= h;
        f.Evaluate(plus, &cost, g_plus);
        f.Evaluate(minus, &cost, g_minus);
        for (int j = 0; j < 4; ++j) hessian(j, i) = (g_plus[j] - g_minus[j]) / (2.0 * h);
    }
    return 0.5 * (hessian + hessian.transpose());
}

// The block means of a record, scaled to unit variance about their mean so that every
// parameter of the fit is of order one.
struct ScaledBlocks {
    std::vector<double> y;
    double block_s = 0.0, mean = 0.0, scale = 1.0;
    double variance = 0.0, difference_variance = 0.0;  // of the unscaled means
};

ScaledBlocks scaledBlockMeans(const std::vector<double>& rate, double dt, std::size_t per_block) {
    constexpr std::size_t kMinBlocks = 200;
    ScaledBlocks b;
    b.block_s = static_cast<double>(per_block) * dt;
    std::vector<double>& y = b.y;
    y.resize(rate.size() / per_block);
    if (y.size() < kMinBlocks)
        throw CalibrationRefused("the still record holds " + std::to_string(y.size()) +
                                 " blocks for the Gauss-Markov likelihood (need " +
                                 std::to_string(kMinBlocks) + "): record for longer");
    for (std::size_t j = 0; j < y.size(); ++j) {
        double s = 0.0;
        for (std::size_t i = 0; i < per_block; ++i) s += rate[j * per_block + i];
        y[j] = s / static_cast<double>(per_block);
    }
    const auto n = static_cast<double>(y.size());
    for (double v : y) b.mean += v / n;
    for (double v : y) b.variance += (v - b.mean) * (v - b.mean) / n;
    for (std::size_t j = 1; j < y.size(); ++j)
        b.difference_variance += (y[j] - y[j - 1]) * (y[j] - y[j - 1]) / (n - 1.0);
    // Rounding leaves a constant record a variance of order 1e-32 of its square.
    if (!(b.variance > 1e-20 * (b.mean * b.mean + 1e-30)) || !std::isfinite(b.variance))
        throw CalibrationRefused("the still record is constant or not finite: no noise to fit");
    b.scale = std::sqrt(b.variance);
    for (double& v : y) v = (v - b.mean) / b.scale;
    return b;
}

// The maximum of the likelihood over ln beta in [ln_beta_min, ln_beta_max]: (ln sigma, ln beta,
// ln white, mu) in the blocks' scaled units, and the negative log-likelihood there.
struct MaximumLikelihood {
    double p[4] = {0.0, 0.0, 0.0, 0.0};
    double negative_log_likelihood = INFINITY;
};

double profileLikelihood(const ScaledBlocks& b, double ln_beta, double* nuisance) {
    return minimise<ProfileLikelihood, 3>(ProfileLikelihood{&b.y, b.block_s, ln_beta}, nuisance);
}

MaximumLikelihood maximiseLikelihood(const ScaledBlocks& b, double ln_beta_min,
                                     double ln_beta_max) {
    double nuisance[3] = {
        0.0, 0.5 * std::log(std::max(0.25 * b.difference_variance / b.variance, 1e-6)), 0.0};
    // A scan of the profile, warm-started from one point to the next, finds the basin.
    constexpr int kScan = 16;
    MaximumLikelihood best;
    double* full = best.p;
    for (int i = 0; i < kScan; ++i) {
        const double ln_beta = ln_beta_min + (ln_beta_max - ln_beta_min) * i / (kScan - 1);
        const double v = profileLikelihood(b, ln_beta, nuisance);
        if (v < best.negative_log_likelihood) {
            best.negative_log_likelihood = v;
            full[0] = nuisance[0], full[1] = ln_beta, full[2] = nuisance[1], full[3] = nuisance[2];
        }
    }
    if (!std::isfinite(best.negative_log_likelihood))
        throw CalibrationRefused("the Gauss-Markov likelihood could not be evaluated");
    double refined[4];
    std::copy(full, full + 4, refined);
    const double refined_nll =
        minimise<FullLikelihood, 4>(FullLikelihood{&b.y, b.block_s}, refined);
    if (refined_nll < best.negative_log_likelihood && refined[1] >= ln_beta_min &&
        refined[1] <= ln_beta_max) {
        best.negative_log_likelihood = refined_nll;
        std::copy(refined, refined + 4, full);
    }
    return best;
}

}  // namespace

GaussMarkovLikelihoodFit fitGaussMarkovLikelihood(const std::vector<double>& rate, double dt,
                                                  int bootstrap_replicates, int threads) {
    const double record_s = dt * static_cast<double>(rate.size());
    if (!(dt > 0.0) || !std::isfinite(record_s))
        throw CalibrationRefused("the still record has no valid sample interval");
    if (bootstrap_replicates < 0 || bootstrap_replicates > 1000)
        throw CalibrationRefused("bootstrap replicates: " + std::to_string(bootstrap_replicates) +
                                 " is outside 0..1000");
    if (threads < 0 || threads > kMaxLikelihoodThreads)
        throw CalibrationRefused("threads: " + std::to_string(threads) + " is outside 0.." +
                                 std::to_string(kMaxLikelihoodThreads));
    // The block is as long as 4000 blocks make it, and short against the correlation time the
    // record itself shows: beta D <= kMaxBlockCorrelation (50 blocks per correlation time, where
    // averaging loses no information worth the name, header). An estimate beyond it gives the
    // next, shorter block, until the estimate at that block is within it or a block is one
    // sample, but only when the record shows it: the likelihood at the shortest correlation time
    // this block resolves, beta = kMaxBlockCorrelation / D, is below the maximum by Wilks' 95 %
    // threshold (a record of white noise alone has a flat likelihood in beta and its estimate
    // anywhere, up to the scan's end). At most kMaxBlocks blocks. Not another fit's beta: the
    // Allan fit's, which shortened it before, mimics white noise on a record of a few
    // correlation times (2.9 and 18 /s against 1/200 to 1/400: one sample per block, 15 times
    // the work in each of the bootstrap's fits).
    constexpr double kMaxBlockCorrelation = 0.02;
    constexpr std::size_t kDefaultBlocks = 4000, kMaxBlocks = 100000;
    constexpr int kMaxBlockPasses = 4;
    const double ln_beta_min = std::log(0.1 / record_s);
    const std::size_t min_per_block = (rate.size() + kMaxBlocks - 1) / kMaxBlocks;
    std::size_t per_block = std::max<std::size_t>(1, rate.size() / kDefaultBlocks);
    ScaledBlocks blocks;
    MaximumLikelihood estimate;
    double ln_beta_max = 0.0;
    for (int pass = 1;; ++pass) {
        blocks = scaledBlockMeans(rate, dt, per_block);
        ln_beta_max = std::log(0.5 / blocks.block_s);
        estimate = maximiseLikelihood(blocks, ln_beta_min, ln_beta_max);
        const double beta = std::exp(estimate.p[1]);
        if (beta * blocks.block_s <= kMaxBlockCorrelation || pass == kMaxBlockPasses) break;
        double nuisance[3] = {estimate.p[0], estimate.p[2], estimate.p[3]};
        const double at_resolved =
            profileLikelihood(blocks, std::log(kMaxBlockCorrelation / blocks.block_s), nuisance);
        if (!(2.0 * (at_resolved - estimate.negative_log_likelihood) > kWilks95)) break;
        const std::size_t shorter =
            std::max({std::size_t{1}, min_per_block,
                      static_cast<std::size_t>(kMaxBlockCorrelation / beta / dt)});
        if (shorter >= per_block) break;
        per_block = shorter;
    }
    const std::vector<double>& y = blocks.y;
    const double block_s = blocks.block_s;
    double* full = estimate.p;
    const double nll_min = estimate.negative_log_likelihood;
    auto profile = [&](double ln_beta, double* start) {
        return profileLikelihood(blocks, ln_beta, start);
    };

    GaussMarkovLikelihoodFit out;
    out.block_s = block_s;
    out.blocks = y.size();
    out.record_s = record_s;
    out.negative_log_likelihood = nll_min;
    // Each side of the likelihood-ratio interval: step out in ln beta until the profile rises
    // by `rise`, then bisect; `nuisance_at_end` gets the profile's other parameters there.
    auto side = [&](double direction, double rise, bool* closed, double* nuisance_at_end) {
        double start[3] = {full[0], full[2], full[3]};
        double inside = full[1], outside = full[1];
        *closed = false;
        for (int step = 0; step < 60 && !*closed; ++step) {
            outside = std::clamp(inside + direction * 0.2, ln_beta_min, ln_beta_max);
            if (outside == inside) break;
            if (profile(outside, start) - nll_min > rise)
                *closed = true;
            else
                inside = outside;
        }
        double end = inside;
        if (*closed) {
            for (int i = 0; i < 14; ++i) {
                const double mid = 0.5 * (inside + outside);
                double s[3] = {start[0], start[1], start[2]};
                (profile(mid, s) - nll_min > rise ? outside : inside) = mid;
            }
            end = 0.5 * (inside + outside);
        }
        std::copy(start, start + 3, nuisance_at_end);
        profile(end, nuisance_at_end);
        return end;
    };
    // Wilks' chi^2_1 threshold (3.84, a signed root of -+1.96) is an asymptote, and with tens of
    // correlation times in the record it is not met: the estimate of beta is skewed upwards (a
    // free mean reads a shorter correlation), so the truth fell below Wilks' interval in 17 of
    // 300 records and above it in none (docs/calibration.md). The interval is therefore the set
    // of beta that the equal-tailed test of the signed root r accepts, each end calibrated where
    // it lies: at the low end r = the 97.5 % quantile of r over records simulated there, at the
    // high end the 2.5 % quantile (a parametric bootstrap of the test, Efron and Tibshirani 1993,
    // ch. 12; DiCiccio, Martin and Stern, Can. J. Stat. 29, 2001, for the signed root). The
    // quantile belongs to the beta tested (it grows as beta L shrinks), so each end is calibrated
    // again where it moved to until its threshold changes by less than kThresholdSettled, in at
    // most kEndRounds rounds. The replicates at Wilks' ends also give the bias of ln beta,
    // removed from the point estimate.
    constexpr int kEndRounds = 4;
    constexpr double kThresholdSettled = 0.1;
    const std::uint64_t seed = recordSeed(y);
    bool closed[2] = {false, false};
    double ends[2], thresholds[2] = {kWilks95, kWilks95}, log_bias[2] = {0.0, 0.0};
    for (int k = 0; k < 2; ++k) {
        const double direction = k == 0 ? -1.0 : 1.0;
        const double level = k == 0 ? 0.975 : 0.025;
        double end_nuisance[3];
        ends[k] = side(direction, 0.5 * kWilks95, &closed[k], end_nuisance);
        for (int round = 0; round < kEndRounds && bootstrap_replicates > 0; ++round) {
            const double at[4] = {end_nuisance[0], ends[k], end_nuisance[1], end_nuisance[2]};
            double bias = 0.0;
            const double root =
                bootstrapSignedRoot(y.size(), block_s, at, level, ln_beta_min, ln_beta_max,
                                    bootstrap_replicates, seed + 2 * round + k, threads, &bias);
            if (!std::isfinite(root)) break;  // too few replicates fitted: Wilks' end stands
            if (round == 0) log_bias[k] = bias;
            // On the low side r > 0, on the high side r < 0; a quantile of the other sign puts
            // the end at the estimate.
            const double threshold = std::pow(std::max(0.0, -direction * root), 2);
            const bool settled = std::abs(threshold - thresholds[k]) < kThresholdSettled;
            thresholds[k] = threshold;
            if (settled) break;
            ends[k] = side(direction, 0.5 * threshold, &closed[k], end_nuisance);
            if (!closed[k]) break;  // open on that side: the range's end is the end
        }
    }
    out.beta_low_closed = closed[0];
    out.beta_high_closed = closed[1];
    out.likelihood_ratio_threshold_low = thresholds[0];
    out.likelihood_ratio_threshold_high = thresholds[1];
    const double ln_low = ends[0], ln_high = ends[1];
    const double bias = 0.5 * (log_bias[0] + log_bias[1]);
    out.beta_mle_per_s = std::exp(full[1]);
    out.beta_per_s = std::clamp(std::exp(full[1] - bias), std::exp(ln_low), std::exp(ln_high));
    out.beta_low_per_s = std::exp(ln_low);
    out.beta_high_per_s = std::exp(ln_high);
    out.beta_sigma_per_s = out.beta_per_s * (ln_high - ln_low) / (2.0 * 1.959963984540054);
    out.sigma_radps = blocks.scale * std::exp(full[0]);
    out.white_noise_radps_sqrthz = blocks.scale * std::exp(full[2]) * std::sqrt(block_s);
    out.mean_radps = blocks.mean + blocks.scale * full[3];
    // sigma's standard deviation from the observed information.
    const Eigen::Matrix4d hessian = observedInformation(y, block_s, full);
    const Eigen::Matrix4d covariance = hessian.inverse();
    if (covariance.allFinite() && covariance(0, 0) > 0.0)
        out.sigma_sigma_radps = out.sigma_radps * std::sqrt(covariance(0, 0));
    return out;
}

double gaussMarkovBetaCramerRao(double record_s, double block_s, double sigma_radps,
                                double beta_per_s, double white_radps_sqrthz, int replicates,
                                std::uint64_t seed) {
    const bool valid = record_s > 0.0 && block_s > 0.0 && record_s / block_s >= 2.0 &&
                       sigma_radps > 0.0 && beta_per_s > 0.0 && white_radps_sqrthz > 0.0 &&
                       replicates >= 1 && replicates <= 10000 && std::isfinite(record_s) &&
                       std::isfinite(sigma_radps) && std::isfinite(beta_per_s) &&
                       std::isfinite(white_radps_sqrthz);
    if (!valid)
        throw CalibrationRefused(
            "the Cramer-Rao bound needs a record longer than two blocks, positive finite sigma, "
            "beta and white noise, and 1..10000 replicates");
    const auto blocks = static_cast<std::size_t>(record_s / block_s);
    // In the fit's scaled units (sigma = 1, mu = 0); the bound on ln beta does not depend on
    // the units or on how the other parameters are written.
    const double p[4] = {0.0, std::log(beta_per_s),
                         std::log(white_radps_sqrthz / std::sqrt(block_s) / sigma_radps), 0.0};
    std::mt19937_64 rng(seed);
    Eigen::Matrix4d information = Eigen::Matrix4d::Zero();
    for (int r = 0; r < replicates; ++r)
        information += observedInformation(simulateBlocks(blocks, block_s, p, rng), block_s, p);
    information /= replicates;
    const Eigen::Matrix4d covariance = information.inverse();
    return covariance.allFinite() && covariance(1, 1) > 0.0 ? std::sqrt(covariance(1, 1))
                                                            : INFINITY;
}

double gaussMarkovBetaOfPath(const std::vector<double>& path, double dt_s) {
    if (path.size() < 3 || !(dt_s > 0.0) || !std::isfinite(dt_s))
        throw CalibrationRefused(
            "the oracle's beta needs three or more points of the path and a "
            "positive sample interval");
    double m = 0.0;
    for (double v : path) m += v / static_cast<double>(path.size());
    double num = 0.0, den = 0.0;
    for (std::size_t j = 1; j < path.size(); ++j) {
        num += (path[j] - m) * (path[j - 1] - m);
        den += (path[j - 1] - m) * (path[j - 1] - m);
    }
    // phi within (0, 1): a path that does not decay (or alternates) gives the range's ends.
    return -std::log(std::clamp(num / den, 1e-12, 1.0 - 1e-12)) / dt_s;
}

}  // namespace imuwb::calib
