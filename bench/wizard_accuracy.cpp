// SPDX-License-Identifier: GPL-3.0-or-later
// How close the calibration wizard's profile comes to the simulator's truth, over seeds and
// over the ways a live stream reaches it: the workbench-demo scenario on the raw board at
// 200 Hz, fed to the wizard's steps in serial-read-sized batches (10 and 37 samples), the
// magnetometer step stopped when it says it is done or 4 s later (the user reads the page
// before going on), the poses in full, 40 s of still gyro; and each of those runs as a user
// also makes them: Next pressed late on the poses (15 s into the still part: the flat pose
// again), and the accelerometer step restarted part-way through the poses and done again.
// Each figure is printed as a fraction of the calibration issue's tolerance, so 1 is the limit.
//   build/bin/wizard_accuracy [SEEDS]
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <string>
#include <vector>

#include "imuwb/calib/profile_comparison.h"
#include "imuwb/io/truth_json.h"
#include "imuwb/sim/simulator.h"
#include "imuwb/sim/trajectory.h"
#include "imuwb/wizard/wizard_result.h"
#include "wizard_demo.h"

using namespace imuwb;

namespace {

struct Tolerance {
    const char* name;
    double limit;
};
const Tolerance kTolerances[] = {
    {"hard iron, % of the field (0.3)", 0.3}, {"soft iron, largest entry, % (0.3)", 0.3},
    {"heading RMS, deg (0.5)", 0.5},          {"accelerometer bias, mg (1)", 1.0},
    {"accelerometer scale, % (0.05)", 0.05},  {"accelerometer misalignment, deg (0.05)", 0.05},
};

}  // namespace

int main(int argc, char** argv) {
    const int seeds = argc > 1 ? std::atoi(argv[1]) : 8;
    const char* kRuns[] = {"in order", "late Next", "restarted"};
    std::map<int, std::map<int, std::vector<double>>> fractions;  // [run][figure]
    std::vector<double> mag_done_s;
    const wizard_demo::WorkbenchDemoParts parts = wizard_demo::workbenchDemoParts();
    for (int seed = 1; seed <= seeds; ++seed) {
        sim::SimulationSpec spec;
        spec.scenario = "workbench-demo";
        spec.sensor_profile = "raw";
        spec.rate_hz = 200.0;
        spec.seed = static_cast<unsigned long>(seed);
        const sim::SimulatedSession sim = sim::simulate(spec);
        const calib::CalibrationProfile truth = io::truthProfile(spec, sim.sensor, sim.session);
        for (int run = 0; run < 3; ++run)
            for (const std::size_t batch : {std::size_t{10}, std::size_t{37}}) {
                for (const double reading_s : {0.0, 4.0}) {
                    wizard::MagnetometerStep mag;
                    wizard::AccelerometerStep acc;
                    wizard::GyroscopeStep gyro;
                    const double done_s =
                        wizard_demo::feedInBatches(sim.session, mag, 0.0, parts.tumble_end_s, batch,
                                                   [&] { return mag.done(); });
                    mag_done_s.push_back(done_s);
                    wizard_demo::feedInBatches(sim.session, mag, done_s,
                                               std::min(parts.tumble_end_s, done_s + reading_s),
                                               batch, [] { return false; });
                    const double late_s = run == 1 ? 15.0 : 0.0;
                    if (run == 2) {
                        wizard_demo::feedInBatches(
                            sim.session, acc, parts.poses_begin_s,
                            parts.poses_begin_s + 0.4 * (parts.poses_end_s - parts.poses_begin_s),
                            batch, [] { return false; });
                        acc.clear();
                    }
                    wizard_demo::feedInBatches(sim.session, acc, parts.poses_begin_s,
                                               parts.poses_end_s + late_s, batch,
                                               [] { return false; });
                    gyro.start(40.0);
                    wizard_demo::feedInBatches(sim.session, gyro, parts.still_begin_s + late_s,
                                               parts.still_end_s, batch,
                                               [&] { return gyro.readyToFit(); });
                    gyro.finish();
                    const auto result = wizard::finishCalibration(mag, acc, gyro, {}, "bench");
                    const auto c = calib::compareProfiles(result.profile, truth);
                    const std::optional<double> figures[] = {
                        c.mag_hard_iron_err_pct_field, c.mag_soft_iron_max_err_pct,
                        c.mag_heading_err_rms_deg,     c.accel_bias_max_err_mg,
                        c.accel_scale_max_err_pct,     c.accel_misalignment_max_err_deg};
                    for (int i = 0; i < 6; ++i)
                        fractions[run][i].push_back(figures[i].value_or(1e9) /
                                                    kTolerances[i].limit);
                }
            }
        std::fprintf(stderr, "seed %d done\n", seed);
    }
    std::sort(mag_done_s.begin(), mag_done_s.end());
    std::printf("| figure (tolerance), %d seeds x 4 runs, median / worst of tolerance |", seeds);
    for (const char* r : kRuns) std::printf(" %s |", r);
    std::printf("\n|---|---|---|---|\n");
    for (int i = 0; i < 6; ++i) {
        std::printf("| %s |", kTolerances[i].name);
        for (int run = 0; run < 3; ++run) {
            std::vector<double>& v = fractions[run][i];
            std::sort(v.begin(), v.end());
            std::printf(" %.3f / %.3f |", v[v.size() / 2], v.back());
        }
        std::printf("\n");
    }
    std::printf("| magnetometer step done at, s of the tumble | %.1f | %.1f |\n",
                mag_done_s[mag_done_s.size() / 2], mag_done_s.back());
    return 0;
}
