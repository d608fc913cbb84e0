// SPDX-License-Identifier: GPL-3.0-or-later
// The calibration's accuracy against the simulator's truth over many seeds (docs/calibration.md):
// the bench workflow (accelerometer and gyro from `six-pose`, magnetometer from `tumble` with
// the accelerometer as the base) and the gyro noise from `static-long`; every figure is
// compare's (profile_comparison.h). Prints a Markdown table of the median and the worst seed.
// Run: build/bin/calibration_accuracy [SEEDS=10] [NOISE_HOURS=2]
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <string>
#include <vector>

#include "imuwb/calib/calibration_run.h"
#include "imuwb/calib/profile_comparison.h"
#include "imuwb/io/truth_json.h"
#include "imuwb/sim/simulator.h"

using namespace imuwb;

namespace {

sim::SimulatedSession simulate(const char* scenario, const char* sensor, unsigned long seed,
                               double duration_s = 0.0) {
    sim::SimulationSpec spec;
    spec.scenario = scenario;
    spec.sensor_profile = sensor;
    spec.seed = seed;
    spec.duration_s = duration_s;
    return sim::simulate(spec);
}

calib::CalibrationProfile truthOf(const sim::SimulatedSession& s) {
    return io::truthProfile({}, s.sensor, s.session);
}

}  // namespace

int main(int argc, char** argv) {
    const int seeds = argc > 1 ? std::atoi(argv[1]) : 10;
    const double noise_hours = argc > 2 ? std::atof(argv[2]) : 2.0;
    std::map<std::string, std::vector<double>> figures;
    auto add = [&](const char* key, const std::optional<double>& v) {
        if (v) figures[key].push_back(*v);
    };
    for (int seed = 1; seed <= seeds; ++seed) {
        const auto poses = simulate("six-pose", "raw", static_cast<unsigned long>(seed));
        const auto tumble = simulate("tumble", "raw", static_cast<unsigned long>(seed));
        calib::CalibrationRequest still_part;
        still_part.accelerometer = still_part.gyroscope = true;
        const auto first = calib::runCalibration(poses.session.samples, still_part);
        calib::CalibrationRequest mag_part;
        mag_part.magnetometer = true;
        const auto board = calib::runCalibration(tumble.session.samples, mag_part, first.profile);
        const auto c = calib::compareProfiles(board.profile, truthOf(poses));
        add("mag_hard_iron_err_pct_field", c.mag_hard_iron_err_pct_field);
        add("mag_soft_iron_max_err_pct", c.mag_soft_iron_max_err_pct);
        add("mag_alignment_err_deg", c.mag_alignment_err_deg);
        add("mag_heading_err_rms_deg", c.mag_heading_err_rms_deg);
        add("mag_heading_err_max_deg", c.mag_heading_err_max_deg);
        figures["mag_residual_pct_field"].push_back(board.magnetometer->quality.residual_rms_pct);
        figures["mag_holdout_pct_field"].push_back(board.magnetometer->quality.holdout_rms_pct);
        add("accel_bias_max_err_mg", c.accel_bias_max_err_mg);
        add("accel_scale_max_err_pct", c.accel_scale_max_err_pct);
        add("accel_misalignment_max_err_deg", c.accel_misalignment_max_err_deg);
        add("gyro_scale_max_err_pct", c.gyro_scale_max_err_pct);
        add("gyro_misalignment_max_err_deg", c.gyro_misalignment_max_err_deg);

        const auto still = simulate("static-long", "calibrated", static_cast<unsigned long>(seed),
                                    noise_hours * 3600.0);
        calib::CalibrationRequest gyro_part;
        gyro_part.gyroscope = true;
        const auto noise = calib::runCalibration(still.session.samples, gyro_part);
        const auto n = calib::compareProfiles(noise.profile, truthOf(still));
        add("gyro_white_noise_max_err_pct", n.gyro_white_noise_max_err_pct);
        add("gyro_beta_max_err_pct", n.gyro_beta_max_err_pct);
        if (noise.gyroscope && noise.gyroscope->beta_cross_check) {
            double worst = 0.0;
            for (int i = 0; i < 3; ++i) {
                const double truth = still.sensor.gyro.beta_per_s(i);
                worst = std::max(
                    worst,
                    100.0 * std::abs((*noise.gyroscope->beta_cross_check)[i].beta_per_s - truth) /
                        truth);
            }
            figures["gyro_beta_autocorrelation_max_err_pct"].push_back(worst);
        }
        std::fprintf(stderr, "seed %d done\n", seed);
    }
    std::printf("| figure (%d seeds, noise from %.1f h) | median | worst |\n|---|---|---|\n", seeds,
                noise_hours);
    for (auto& [key, v] : figures) {
        std::sort(v.begin(), v.end());
        std::printf("| %s | %.4g | %.4g |\n", key.c_str(), v[v.size() / 2], v.back());
    }
    return 0;
}
