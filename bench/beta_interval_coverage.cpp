// SPDX-License-Identifier: GPL-3.0-or-later
// Whether the gyro's Gauss-Markov beta comes with an honest confidence interval (issue 13,
// point 6): SEEDS two-hour still records of the calibrated board at 100 Hz (beta 1/200,
// 1/300, 1/400 per s), each fitted as `calibrate gyro` does (gyro_bias_fit.h); per axis,
// whether the 95 % interval holds the true beta, and the estimates' spread against the
// Cramer-Rao bound sqrt(2 beta / L).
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

int main(int argc, char** argv) {
    const int seeds = argc > 1 ? std::atoi(argv[1]) : 100;
    const double hours = argc > 2 ? std::atof(argv[2]) : 2.0;
    int within[3] = {0, 0, 0}, within_log[3] = {0, 0, 0}, resolved[3] = {0, 0, 0};
    std::vector<double> estimates[3];
    double truth[3] = {0, 0, 0};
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
        for (int a = 0; a < 3; ++a) {
            const calib::GyroNoiseModel& m = (*fit.noise)[static_cast<std::size_t>(a)];
            truth[a] = sim.sensor.gyro.beta_per_s(a);
            resolved[a] += m.gm_resolved;
            estimates[a].push_back(m.gm_beta_per_s);
            within[a] += std::abs(m.gm_beta_per_s - truth[a]) <= 1.96 * m.gm_beta_sigma;
            // The same sigma as an interval in log beta (beta is positive and its estimate
            // skewed): beta * exp(+-1.96 sigma / beta).
            const double rel = m.gm_beta_sigma / m.gm_beta_per_s;
            within_log[a] += std::abs(std::log(truth[a] / m.gm_beta_per_s)) <= 1.96 * rel;
        }
        std::fprintf(stderr, "seed %d done\n", seed);
    }
    std::printf(
        "| axis (true beta) | fits | resolved | 95 %% interval holds the truth | as a log "
        "interval | spread of the estimate / beta | Cramer-Rao sqrt(2/(beta L)) | ratio |\n"
        "|---|---|---|---|---|---|---|---|\n");
    for (int a = 0; a < 3; ++a) {
        const std::vector<double>& e = estimates[a];
        if (e.empty()) continue;
        double mean = 0.0, var = 0.0;
        for (double x : e) mean += x / e.size();
        for (double x : e) var += (x - truth[a]) * (x - truth[a]) / e.size();
        const double spread = std::sqrt(var) / truth[a];
        const double crb = std::sqrt(2.0 / (truth[a] * length_s));
        std::printf("| %c (1/%.0f s) | %zu | %d | %.1f %% | %.1f %% | %.3f | %.3f | %.2f |\n",
                    "xyz"[a], 1.0 / truth[a], e.size(), resolved[a], 100.0 * within[a] / e.size(),
                    100.0 * within_log[a] / e.size(), spread, crb, spread / crb);
    }
    return 0;
}
