// SPDX-License-Identifier: GPL-3.0-or-later
// Whether the gyro's Gauss-Markov beta comes with an honest confidence interval (issue 13,
// point 6): SEEDS two-hour still records of the calibrated board at 100 Hz (beta 1/200,
// 1/300, 1/400 per s), each fitted as `calibrate gyro` does (gyro_bias_fit.h); per axis and
// per estimator (the exact likelihood the profile takes, gauss_markov_likelihood.h, and the
// Allan fit it replaced), whether the 95 % interval holds the true beta, and the estimates'
// spread against the continuous-path bound sqrt(2 / (beta L)), against the record's own
// Cramer-Rao bound (gauss_markov_likelihood.h) and against an oracle that sees the same seeds'
// true bias paths without white noise (below): the seeds' own share of the spread.
//   build/bin/beta_interval_coverage [SEEDS] [HOURS]   (docs/calibration.md: 100 seeds, 2 h)
//   build/bin/beta_interval_coverage --oracle-paths N [HOURS]   (the oracle alone on N exact
//       Gauss-Markov paths per axis, no simulator and no fit: its spread in expectation)
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <random>
#include <vector>

#include "imuwb/calib/gauss_markov_likelihood.h"
#include "imuwb/calib/gyro_bias_fit.h"
#include "imuwb/calib/still_detection.h"
#include "imuwb/sim/sensor_model.h"
#include "imuwb/sim/simulator.h"

using namespace imuwb;

namespace {

struct Tally {
    int fits = 0, held = 0, resolved = 0;
    std::vector<double> relative;  // estimate / truth, per seed
    void add(double estimate, double low, double high, bool is_resolved, double truth) {
        ++fits;
        held += low <= truth && truth <= high;
        resolved += is_resolved;
        relative.push_back(estimate / truth);
    }
    double rms() const {
        double s = 0.0;
        for (double r : relative) s += (r - 1.0) * (r - 1.0);
        return std::sqrt(s / static_cast<double>(relative.size()));
    }
    double sd() const {
        double m = 0.0, s = 0.0;
        for (double r : relative) m += r / static_cast<double>(relative.size());
        for (double r : relative) s += (r - m) * (r - m);
        return std::sqrt(s / static_cast<double>(relative.size()));
    }
    // `bound`: the record's own Cramer-Rao bound (gaussMarkovBetaCramerRao); `oracle`: the
    // oracle's tally on the same seeds.
    void print(const char* estimator, char axis, double truth, double length_s, double bound,
               const Tally& oracle) const {
        if (fits == 0) return;
        const double continuous = std::sqrt(2.0 / (truth * length_s));
        std::printf(
            "| %c (1/%.0f s) | %s | %d | %d | %.1f %% | %.3f | %.3f | %.3f | %.2f | %.2f | "
            "%.2f |\n",
            axis, 1.0 / truth, estimator, fits, resolved, 100.0 * held / fits, rms(), sd(),
            continuous, rms() / bound, sd() / bound, sd() / oracle.sd());
    }
};

// The oracle on `paths` exact Gauss-Markov paths per axis of the simulator's gyro, read at the
// likelihood's block length (L / 4000): the spread the record's length allows, in expectation.
int oracleOnly(int paths, double hours) {
    const sim::SensorModel m = sim::makeSensorModel("calibrated", 1);
    const double length_s = hours * 3600.0, block_s = length_s / 4000.0;
    std::printf(
        "| axis | beta L | paths | oracle's RMS error / beta | its spread | sqrt(2/(beta L)) "
        "| RMS / bound | spread / bound |\n|---|---|---|---|---|---|---|---|\n");
    for (int a = 0; a < 3; ++a) {
        const double beta = m.gyro.beta_per_s(a), sigma = m.gyro.bias_sigma_radps(a);
        const double phi = std::exp(-beta * block_s), step = sigma * std::sqrt(1.0 - phi * phi);
        std::mt19937_64 rng(static_cast<std::uint64_t>(a) + 1);
        std::normal_distribution<double> n(0.0, 1.0);
        Tally t;
        std::vector<double> path(4000);
        for (int p = 0; p < paths; ++p) {
            double b = sigma * n(rng);
            for (double& v : path) {
                v = b;
                b = phi * b + step * n(rng);
            }
            t.add(calib::gaussMarkovBetaOfPath(path, block_s), 0.0, 0.0, true, beta);
        }
        const double bound = std::sqrt(2.0 / (beta * length_s));
        std::printf("| %c | %.0f | %d | %.3f | %.3f | %.3f | %.2f | %.2f |\n", "xyz"[a],
                    beta * length_s, paths, t.rms(), t.sd(), bound, t.rms() / bound,
                    t.sd() / bound);
    }
    return 0;
}

}  // namespace

// SEEDS or N 1..100000, HOURS in (0, 100]; anything else is refused with the range.
bool argumentsInRange(int count, double hours) {
    if (count >= 1 && count <= 100000 && hours > 0.0 && hours <= 100.0) return true;
    std::fprintf(stderr,
                 "beta_interval_coverage: SEEDS (or N) must be 1..100000 and HOURS in (0, 100]\n");
    return false;
}

int main(int argc, char** argv) {
    if (argc > 2 && std::strcmp(argv[1], "--oracle-paths") == 0) {
        const int paths = std::atoi(argv[2]);
        const double hours = argc > 3 ? std::atof(argv[3]) : 2.0;
        return argumentsInRange(paths, hours) ? oracleOnly(paths, hours) : 2;
    }
    const int seeds = argc > 1 ? std::atoi(argv[1]) : 100;
    const double hours = argc > 2 ? std::atof(argv[2]) : 2.0;
    if (!argumentsInRange(seeds, hours)) return 2;
    Tally likelihood[3], mle[3], allan[3], oracle[3];
    double truth[3] = {0, 0, 0}, sigma[3] = {0, 0, 0}, white = 0.0;
    const double length_s = hours * 3600.0;
    for (int seed = 1; seed <= seeds; ++seed) {
        sim::SimulationSpec spec;
        spec.scenario = "static-long";
        spec.duration_s = length_s;
        spec.seed = static_cast<unsigned long>(seed);
        const sim::SimulatedSession sim = sim::simulate(spec);
        const auto still = calib::detectStillIntervals(sim.session.samples);
        const calib::GyroBiasFit fit = calib::fitGyroBias(sim.session.samples, still, 600.0);
        if (!fit.noise) continue;
        const double rate_hz = static_cast<double>(sim.session.samples.size() - 1) / length_s;
        const double block_s = length_s / 4000.0;
        const auto every = static_cast<std::size_t>(std::lround(block_s * rate_hz));
        for (std::size_t a = 0; a < 3; ++a) {
            truth[a] = sim.sensor.gyro.beta_per_s(static_cast<int>(a));
            sigma[a] = sim.sensor.gyro.bias_sigma_radps(static_cast<int>(a));
            white = sim.sensor.gyro.noise_density_radps_sqrthz;
            const calib::GyroNoiseModel& m = (*fit.noise)[a];
            // The oracle (gaussMarkovBetaOfPath): the seed's true bias path at the likelihood's
            // block length, without white noise; 100 seeds measure a spread to about +-10 %.
            std::vector<double> path;
            for (std::size_t i = 0; i < sim.session.true_gyro_bias_radps.size(); i += every)
                path.push_back(sim.session.true_gyro_bias_radps[i](static_cast<int>(a)));
            oracle[a].add(calib::gaussMarkovBetaOfPath(path, static_cast<double>(every) / rate_hz),
                          0.0, 0.0, true, truth[a]);
            allan[a].add(m.gm_beta_per_s, m.gm_beta_per_s - 1.96 * m.gm_beta_sigma,
                         m.gm_beta_per_s + 1.96 * m.gm_beta_sigma, m.gm_resolved, truth[a]);
            if (fit.gauss_markov) {
                const calib::GaussMarkovLikelihoodFit& l = (*fit.gauss_markov)[a];
                likelihood[a].add(l.beta_per_s, l.beta_low_per_s, l.beta_high_per_s, l.resolved(),
                                  truth[a]);
                mle[a].add(l.beta_mle_per_s, l.beta_low_per_s, l.beta_high_per_s, l.resolved(),
                           truth[a]);
                std::fprintf(stderr,
                             "seed %d %c: beta*L %.1f estimate %.2f [%.2f, %.2f] x truth, "
                             "thresholds %.2f %.2f, sigma %.2f x\n",
                             seed, "xyz"[a], truth[a] * length_s, l.beta_per_s / truth[a],
                             l.beta_low_per_s / truth[a], l.beta_high_per_s / truth[a],
                             l.likelihood_ratio_threshold_low, l.likelihood_ratio_threshold_high,
                             l.sigma_radps / sim.sensor.gyro.bias_sigma_radps(static_cast<int>(a)));
            }
        }
        std::fprintf(stderr, "seed %d done\n", seed);
    }
    // The bound of the record as the fit reads it (blocks of L / 4000, mu, sigma and the white
    // noise unknown), at the simulator's true parameters.
    double bound[3] = {0, 0, 0};
    for (int a = 0; a < 3; ++a)
        bound[a] = calib::gaussMarkovBetaCramerRao(length_s, length_s / 4000.0, sigma[a], truth[a],
                                                   white, 400);
    std::printf(
        "| axis (true beta) | estimator | fits | resolved | 95 %% interval holds the truth | "
        "RMS error / beta | spread (sd) / beta | sqrt(2/(beta L)) | RMS / record's Cramer-Rao | "
        "spread / record's Cramer-Rao | spread / oracle's |\n"
        "|---|---|---|---|---|---|---|---|---|---|---|\n");
    for (int a = 0; a < 3; ++a)
        likelihood[a].print("likelihood", "xyz"[a], truth[a], length_s, bound[a], oracle[a]);
    for (int a = 0; a < 3; ++a)
        mle[a].print("likelihood, bias not removed", "xyz"[a], truth[a], length_s, bound[a],
                     oracle[a]);
    for (int a = 0; a < 3; ++a)
        allan[a].print("Allan fit", "xyz"[a], truth[a], length_s, bound[a], oracle[a]);
    for (int a = 0; a < 3; ++a)
        oracle[a].print("oracle (the true bias path, bias not removed)", "xyz"[a], truth[a],
                        length_s, bound[a], oracle[a]);
    return 0;
}
