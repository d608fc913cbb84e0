// SPDX-License-Identifier: GPL-3.0-or-later
// The magnetometer fit on 10 000 raw samples of a simulated tumble (target: under 50 ms, fast
// enough to refit live while samples arrive); the overlapping Allan deviation of 2 h at 1 kHz
// (7.2 M samples, one axis; target: under 2 s); the gyro scale fit and the magnetometer
// alignment on the simulator's six-pose and tumble; the gyro's noise model from a 10-minute
// still record (docs/calibration.md, "Speed").
// Run: build/bin/bench_calibration --benchmark_repetitions=5
// --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <cmath>
#include <random>

#include "imuwb/calib/accelerometer_fit.h"
#include "imuwb/calib/allan_deviation.h"
#include "imuwb/calib/gyro_bias_fit.h"
#include "imuwb/calib/gyro_scale_fit.h"
#include "imuwb/calib/magnetometer_alignment.h"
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

void allanDeviationTwoHoursAt1kHz(benchmark::State& state) {
    std::mt19937_64 rng(1);
    std::normal_distribution<double> n(0.0, 1.7e-4 * std::sqrt(1000.0));
    std::vector<double> x(7'200'000);
    for (double& v : x) v = n(rng);
    for (auto _ : state) benchmark::DoNotOptimize(imuwb::calib::overlappingAllanDeviation(x, 1e-3));
    state.counters["samples"] = static_cast<double>(x.size());
}

imuwb::sim::SimulatedSession rawSession(const char* scenario) {
    imuwb::sim::SimulationSpec spec;
    spec.scenario = scenario;
    spec.sensor_profile = "raw";
    return imuwb::sim::simulate(spec);
}

void gyroScaleFitSixPose(benchmark::State& state) {
    const auto sim = rawSession("six-pose");
    const auto still = imuwb::calib::detectStillIntervals(sim.session.samples);
    const auto acc = imuwb::calib::fitAccelerometer(still);
    for (auto _ : state)
        benchmark::DoNotOptimize(
            imuwb::calib::fitGyroScale(sim.session.samples, still, acc.calibration));
}

void magnetometerAlignmentTumble(benchmark::State& state) {
    const auto sim = rawSession("tumble");
    std::vector<imuwb::Vec3> mag;
    for (const auto& s : sim.session.samples) mag.push_back(s.mag_uT);
    const auto iron = imuwb::calib::fitMagnetometer(mag);
    imuwb::calib::AccelerometerCalibration acc;
    acc.bias_mps2 = sim.sensor.acc.bias_mps2;
    acc.scale = sim.sensor.acc.scale;
    acc.misalignment_rad = sim.sensor.acc.misalignment_rad;
    for (auto _ : state)
        benchmark::DoNotOptimize(
            imuwb::calib::fitMagnetometerAlignment(sim.session.samples, iron.calibration, acc));
    state.counters["samples"] = static_cast<double>(sim.session.samples.size());
}

}  // namespace

BENCHMARK(magnetometerFit)->Unit(benchmark::kMillisecond);
BENCHMARK(allanDeviationTwoHoursAt1kHz)->Unit(benchmark::kMillisecond);
BENCHMARK(gyroScaleFitSixPose)->Unit(benchmark::kMillisecond);
// The gyro noise of the simulator's 10-minute still recording at 100 Hz, three axes, as
// `calibrate gyro` fits it (Allan deviation and fit, the Gauss-Markov likelihood with its
// bootstrapped interval, the autocorrelation cross-check). Its bias wanders with a correlation
// time of 200-400 s, so the record holds a few of them: where the likelihood works hardest.
void gyroNoiseTenMinuteStill(benchmark::State& state) {
    imuwb::sim::SimulationSpec spec;
    spec.scenario = "static-long";
    spec.duration_s = 600.0;
    const auto sim = imuwb::sim::simulate(spec);
    imuwb::calib::StillInterval whole;
    whole.last = sim.session.samples.size() - 1;
    whole.t_end_s = sim.session.samples.back().t_s;
    for (auto _ : state)
        benchmark::DoNotOptimize(imuwb::calib::fitGyroBias(sim.session.samples, {whole}));
    state.counters["samples"] = static_cast<double>(sim.session.samples.size());
}

BENCHMARK(magnetometerAlignmentTumble)->Unit(benchmark::kMillisecond);
BENCHMARK(gyroNoiseTenMinuteStill)->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
