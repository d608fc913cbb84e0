// SPDX-License-Identifier: GPL-3.0-or-later
// One filter step per iteration over a simulated tumble; reports samples/s on one core.
// Run: build/bin/bench_filters --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include "imuwb/filter_factory.h"
#include "imuwb/sim/simulator.h"

namespace {

const std::vector<imuwb::ImuSample>& tumbleSamples() {
    static const std::vector<imuwb::ImuSample> samples = [] {
        imuwb::sim::SimulationSpec spec;
        spec.scenario = "tumble";
        spec.duration_s = 120.0;
        return imuwb::sim::simulate(spec).session.samples;
    }();
    return samples;
}

void filterStep(benchmark::State& state, const std::string& name) {
    const auto& samples = tumbleSamples();
    auto filter = imuwb::makeFilter(name);
    std::size_t i = 0;
    for (auto _ : state) {
        if (i == samples.size()) {
            i = 0;
            filter->reset();
        }
        benchmark::DoNotOptimize(filter->update(samples[i++]));
    }
    state.SetItemsProcessed(state.iterations());
}

}  // namespace

BENCHMARK_CAPTURE(filterStep, paper, std::string("paper"));
BENCHMARK_CAPTURE(filterStep, paper_naive, std::string("paper-naive"));
BENCHMARK_CAPTURE(filterStep, robust, std::string("robust"));
BENCHMARK_CAPTURE(filterStep, gyro, std::string("gyro"));

BENCHMARK_MAIN();
