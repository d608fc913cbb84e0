// SPDX-License-Identifier: GPL-3.0-or-later
// How close the calibration wizard's profile comes to the simulator's truth, over seeds and
// over the ways a live stream reaches it: the workbench-demo scenario on the raw board at
// 200 Hz, fed to the wizard's steps in serial-read-sized batches (10 and 37 samples), the
// magnetometer step stopped when it says it is done or 4 s later (the user reads the page
// before going on), the poses in full, 40 s of still gyro. Each figure is printed as a
// fraction of the calibration issue's tolerance, so 1 is the limit.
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

using namespace imuwb;

namespace {

// When the scenario's parts play (the simulator's sequence, trajectory.h).
const std::unique_ptr<sim::Trajectory> kDemo = sim::makeTrajectory("workbench-demo", 1);
const double kTumbleEnd = sim::scenarioPart(*kDemo, "tumble").end_s;
const double kPosesBegin = sim::scenarioPart(*kDemo, "six-pose").begin_s;
const double kPosesEnd = sim::scenarioPart(*kDemo, "six-pose").end_s;
const double kStillBegin = sim::scenarioPart(*kDemo, "static").begin_s;
const double kStillEnd = sim::scenarioPart(*kDemo, "static").end_s;

// Feeds the samples with t in [begin, end) in batches of `batch`, until `stop` says so;
// returns the time reached.
template <class Step, class Stop>
double feed(const Session& session, Step& step, double begin, double end, std::size_t batch,
            Stop stop) {
    std::vector<ImuSample> pending;
    for (const ImuSample& s : session.samples) {
        if (s.t_s < begin || s.t_s >= end) continue;
        pending.push_back(s);
        if (pending.size() < batch) continue;
        step.add(pending);
        pending.clear();
        if (stop()) return s.t_s;
    }
    step.add(pending);
    return end;
}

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
    std::map<int, std::vector<double>> fractions;
    std::vector<double> mag_done_s;
    for (int seed = 1; seed <= seeds; ++seed) {
        sim::SimulationSpec spec;
        spec.scenario = "workbench-demo";
        spec.sensor_profile = "raw";
        spec.rate_hz = 200.0;
        spec.seed = static_cast<unsigned long>(seed);
        const sim::SimulatedSession sim = sim::simulate(spec);
        const calib::CalibrationProfile truth = io::truthProfile(spec, sim.sensor, sim.session);
        for (const std::size_t batch : {std::size_t{10}, std::size_t{37}}) {
            for (const double reading_s : {0.0, 4.0}) {
                wizard::MagnetometerStep mag;
                wizard::AccelerometerStep acc;
                wizard::GyroscopeStep gyro;
                const double done_s =
                    feed(sim.session, mag, 0.0, kTumbleEnd, batch, [&] { return mag.done(); });
                mag_done_s.push_back(done_s);
                feed(sim.session, mag, done_s, std::min(kTumbleEnd, done_s + reading_s), batch,
                     [] { return false; });
                feed(sim.session, acc, kPosesBegin, kPosesEnd, batch, [] { return false; });
                gyro.start(40.0);
                feed(sim.session, gyro, kStillBegin, kStillEnd, batch,
                     [&] { return gyro.readyToFit(); });
                gyro.finish();
                const auto result = wizard::finishCalibration(mag, acc, gyro, {}, "bench");
                const auto c = calib::compareProfiles(result.profile, truth);
                const std::optional<double> figures[] = {
                    c.mag_hard_iron_err_pct_field, c.mag_soft_iron_max_err_pct,
                    c.mag_heading_err_rms_deg,     c.accel_bias_max_err_mg,
                    c.accel_scale_max_err_pct,     c.accel_misalignment_max_err_deg};
                for (int i = 0; i < 6; ++i)
                    fractions[i].push_back(figures[i].value_or(1e9) / kTolerances[i].limit);
            }
        }
        std::fprintf(stderr, "seed %d done\n", seed);
    }
    std::sort(mag_done_s.begin(), mag_done_s.end());
    std::printf(
        "| figure (tolerance), %d seeds x 4 runs | median / tolerance | worst / tolerance |\n"
        "|---|---|---|\n",
        seeds);
    for (auto& [i, v] : fractions) {
        std::sort(v.begin(), v.end());
        std::printf("| %s | %.3f | %.3f |\n", kTolerances[i].name, v[v.size() / 2], v.back());
    }
    std::printf("| magnetometer step done at, s of the tumble | %.1f | %.1f |\n",
                mag_done_s[mag_done_s.size() / 2], mag_done_s.back());
    return 0;
}
