// SPDX-License-Identifier: GPL-3.0-or-later
// The magnetometer fit on 10 000 raw samples of a simulated tumble (target: under 50 ms, fast
// enough to refit live while samples arrive).
// Run: build/bin/bench_calibration --benchmark_repetitions=5
// --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include "imuwb/calib/magnetometer_fit.h"
#include "imuwb/sim/simulator.h"

namespace {

void magnetometerFit(benchmark::State& state) {
    imuwb::sim::SimulationSpec spec;
    spec.scenario = "tumble";
    spec.sensor_profile = "raw";
    spec.duration_s = 99.99;  // 10 000 samples at 100 Hz
    const auto sim = imuwb::sim::simulate(spec);
    std::vector<imuwb::Vec3> mag;
    for (const auto& s : sim.session.samples) mag.push_back(s.mag_uT);
    for (auto _ : state) benchmark::DoNotOptimize(imuwb::calib::fitMagnetometer(mag));
    state.counters["samples"] = static_cast<double>(mag.size());
}

}  // namespace

BENCHMARK(magnetometerFit)->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
