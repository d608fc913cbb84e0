// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Independent pieces of a fit on the machine's cores: the bootstrap's replicates, each fitted on
// its own (gauss_markov_likelihood.cpp).

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <thread>
#include <vector>

namespace imuwb::calib {

// Calls work(i) once for each i in [0, n), on up to `threads` threads (0: one per core), the
// calling thread among them. The order of the calls is not defined, so work(i) must write only
// what belongs to i. `work` must not throw.
template <class Work>
void parallelFor(std::size_t n, int threads, const Work& work) {
    const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
    const std::size_t wanted = threads > 0 ? static_cast<std::size_t>(threads) : cores;
    const std::size_t count = std::max<std::size_t>(1, std::min(wanted, n));
    std::atomic<std::size_t> next{0};
    const auto run = [&] {
        for (std::size_t i; (i = next++) < n;) work(i);
    };
    std::vector<std::thread> pool;
    pool.reserve(count - 1);
    for (std::size_t t = 1; t < count; ++t) pool.emplace_back(run);
    run();
    for (std::thread& t : pool) t.join();
}

}  // namespace imuwb::calib
