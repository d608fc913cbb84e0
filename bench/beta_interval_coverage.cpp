// SPDX-License-Identifier: GPL-3.0-or-later
// Whether the gyro's Gauss-Markov beta comes with an honest confidence interval (issue 13,
// point 6): SEEDS two-hour still records of the calibrated board at 100 Hz (beta 1/200,
// 1/300, 1/400 per s), each fitted as `calibrate gyro` does (gyro_bias_fit.h); per axis and
// per estimator (the exact likelihood the profile takes, gauss_markov_likelihood.h, and the
// Allan fit it replaced), whether the 95 % interval holds the true beta, and the estimates'
// spread against the continuous-path bound sqrt(2 / (beta L)) and against the record's own
// Cramer-Rao bound (gauss_markov_likelihood.h).
//   build/bin/beta_interval_coverage [SEEDS] [HOURS]   (docs/calibration.md: 100 seeds, 2 h)
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "imuwb/calib/gyro_bias_fit.h"
#include "imuwb/calib/still_detection.h"
#include "imuwb/sim/simulator.h"

using namespace imuwb;

namespace {

struct Tally {
    int fits = 0, held = 0, resolved = 0;
    double squared_relative_error = 0.0;
    void add(double estimate, double low, double high, bool is_resolved, double truth) {
        ++fits;
        held += low <= truth && truth <= high;
        resolved += is_resolved;
        squared_relative_error += std::pow(estimate / truth - 1.0, 2);
    }
    // `bound`: the record's own Cramer-Rao bound (gaussMarkovBetaCramerRao).
    void print(const char* estimator, char axis, double truth, double length_s,
               double bound) const {
        if (fits == 0) return;
        const double spread = std::sqrt(squared_relative_error / fits);
        const double continuous = std::sqrt(2.0 / (truth * length_s));
        std::printf(
            "| %c (1/%.0f s) | %s | %d | %d | %.1f %% | %.3f | %.3f | %.2f | %.3f | %.2f |\n", axis,
            1.0 / truth, estimator, fits, resolved, 100.0 * held / fits, spread, continuous,
            spread / continuous, bound, spread / bound);
    }
};

}  // namespace

int main(int argc, char** argv) {
    const int seeds = argc > 1 ? std::atoi(argv[1]) : 100;
    const double hours = argc > 2 ? std::atof(argv[2]) : 2.0;
    Tally likelihood[3], mle[3], allan[3];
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
        for (std::size_t a = 0; a < 3; ++a) {
            truth[a] = sim.sensor.gyro.beta_per_s(static_cast<int>(a));
            sigma[a] = sim.sensor.gyro.bias_sigma_radps(static_cast<int>(a));
            white = sim.sensor.gyro.noise_density_radps_sqrthz;
            const calib::GyroNoiseModel& m = (*fit.noise)[a];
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
        "RMS error / beta | sqrt(2/(beta L)) | ratio | Cramer-Rao of the record | ratio |\n"
        "|---|---|---|---|---|---|---|---|---|---|\n");
    for (int a = 0; a < 3; ++a)
        likelihood[a].print("likelihood", "xyz"[a], truth[a], length_s, bound[a]);
    for (int a = 0; a < 3; ++a)
        mle[a].print("likelihood, bias not removed", "xyz"[a], truth[a], length_s, bound[a]);
    for (int a = 0; a < 3; ++a) allan[a].print("Allan fit", "xyz"[a], truth[a], length_s, bound[a]);
    return 0;
}
