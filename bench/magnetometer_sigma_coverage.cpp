// SPDX-License-Identifier: GPL-3.0-or-later
// Whether the magnetometer fit's hard-iron sigma is honest when the data cover only part of
// the sphere (issue 13, point 3): simulated raw tumbles restricted to caps of the sphere (the
// board turned only so far), from 25 % to 100 % coverage, fitted; for each accepted fit,
// whether the true hard-iron error lies within 3 sigma on every axis. Printed as a table by
// coverage, with the refusals.
//   build/bin/magnetometer_sigma_coverage [SEEDS]   (docs/calibration.md: 25 seeds)
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <numbers>
#include <random>
#include <vector>

#include "imuwb/calib/magnetometer_fit.h"
#include "partial_coverage.h"

using namespace imuwb;

int main(int argc, char** argv) {
    const int seeds = argc > 1 ? std::atoi(argv[1]) : 30;
    // Cap half-angles [deg]: about 25 % of the sphere at 60 deg, all of it at 180.
    const double caps_deg[] = {60.0, 70.0, 80.0, 90.0, 105.0, 120.0, 140.0, 180.0};
    struct Bin {
        double low, high;
        int runs = 0, accepted = 0, within = 0;
        std::vector<double> ratio;  // largest |error| / sigma over the axes
    };
    std::vector<Bin> bins = {{25, 40}, {40, 60}, {60, 80}, {80, 101}};
    for (int seed = 1; seed <= seeds; ++seed) {
        sim::SimulationSpec spec;
        spec.scenario = "tumble";
        spec.sensor_profile = "raw";
        spec.seed = static_cast<unsigned long>(seed);
        const sim::SimulatedSession sim = sim::simulate(spec);
        std::mt19937_64 rng(static_cast<unsigned long>(seed) * 7919ULL);
        std::normal_distribution<double> normal;
        for (const double cap_deg : caps_deg) {
            const Vec3 centre = Vec3(normal(rng), normal(rng), normal(rng)).normalized();
            const double half = cap_deg * std::numbers::pi / 180.0;
            const double coverage = partial_coverage::trueCapCoverage(sim, centre, half);
            auto bin = std::find_if(bins.begin(), bins.end(), [&](const Bin& b) {
                return coverage >= b.low && coverage < b.high;
            });
            if (bin == bins.end()) continue;
            ++bin->runs;
            try {
                const calib::MagnetometerFit fit =
                    calib::fitMagnetometer(partial_coverage::capOf(sim, centre, half));
                ++bin->accepted;
                const Vec3 error = fit.calibration.hard_iron_uT - sim.sensor.mag.hard_iron_uT;
                const Vec3 sigma = fit.calibration.hard_iron_sigma_uT;
                double worst = 0.0;
                for (int i = 0; i < 3; ++i)
                    worst = std::max(worst, std::abs(error(i)) / std::max(sigma(i), 1e-12));
                bin->within += worst <= 3.0;
                bin->ratio.push_back(worst);
            } catch (const calib::CalibrationRefused&) {
            }
        }
        std::fprintf(stderr, "seed %d done\n", seed);
    }
    std::printf(
        "| coverage, %% | runs | accepted | error within 3 sigma (every axis) | median largest "
        "|error| / sigma |\n|---|---|---|---|---|\n");
    int all_accepted = 0, all_within = 0;
    for (Bin& b : bins) {
        std::sort(b.ratio.begin(), b.ratio.end());
        all_accepted += b.accepted;
        all_within += b.within;
        std::printf("| %.0f-%.0f | %d | %d | %.1f %% | %.2f |\n", b.low, std::min(b.high, 100.0),
                    b.runs, b.accepted, b.accepted ? 100.0 * b.within / b.accepted : 0.0,
                    b.ratio.empty() ? 0.0 : b.ratio[b.ratio.size() / 2]);
    }
    std::printf("| all | | %d | %.1f %% | |\n", all_accepted,
                all_accepted ? 100.0 * all_within / all_accepted : 0.0);
    return 0;
}
