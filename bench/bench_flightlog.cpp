// SPDX-License-Identifier: GPL-3.0-or-later
// ULog parsing speed (target: at least 100 MB/s) on the real PX4 logs in ../shared, and the
// mapping to a session. Run: build/bin/bench_flightlog --benchmark_repetitions=5
// --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <fstream>
#include <iterator>

#include "imuwb/flightlog/flight_log_session.h"

namespace {

std::vector<std::uint8_t> logBytes(const char* name) {
    std::ifstream in(std::string(IMUWB_SHARED_DIR) + "/datasets/px4-ulog/" + name,
                     std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void parse(benchmark::State& state, const char* name) {
    const auto bytes = logBytes(name);
    if (bytes.empty()) {
        state.SkipWithError("log not found");
        return;
    }
    for (auto _ : state) benchmark::DoNotOptimize(imuwb::flightlog::parseUlog(bytes));
    state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * bytes.size()));
}

void toSession(benchmark::State& state, const char* name) {
    const auto log = imuwb::flightlog::parseUlog(logBytes(name));
    for (auto _ : state) benchmark::DoNotOptimize(imuwb::flightlog::ulogSession(log));
    state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * log.bytes.size()));
}

}  // namespace

BENCHMARK_CAPTURE(parse, cube_orange_bench, "sample_log_small.ulg")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(parse, sitl_events, "sample_px4_events.ulg")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(parse, sitl_groundtruth, "sample_logging_tagged_and_default_params.ulg")
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(toSession, sitl_groundtruth, "sample_logging_tagged_and_default_params.ulg")
    ->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
