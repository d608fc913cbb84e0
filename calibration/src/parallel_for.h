// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Independent pieces of a fit on the machine's cores: the bootstrap's replicates, each fitted on
// its own (gauss_markov_likelihood.cpp).

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <exception>
#include <mutex>
#include <system_error>
#include <thread>
#include <vector>

namespace imuwb::calib {

// Calls work(i) once for each i in [0, n), on up to `threads` threads (0: one per core; never
// more than `max_threads` or n), the calling thread among them. The order of the calls is not
// defined, so work(i) must write only what belongs to i. A thread the system refuses to start
// (a process limit) leaves its share to the others. The first exception `work` throws is
// rethrown here once every thread has stopped; the calls not yet started are not made.
template <class Work>
void parallelFor(std::size_t n, int threads, std::size_t max_threads, const Work& work) {
    const std::size_t cores = std::max(1u, std::thread::hardware_concurrency());
    const std::size_t wanted = threads > 0 ? static_cast<std::size_t>(threads) : cores;
    const std::size_t count = std::max<std::size_t>(1, std::min({wanted, max_threads, n}));
    std::atomic<std::size_t> next{0};
    std::exception_ptr failure;
    std::mutex failure_mutex;
    const auto run = [&] {
        try {
            for (std::size_t i; (i = next++) < n;) work(i);
        } catch (...) {
            next = n;  // the others stop after their current call
            const std::lock_guard lock(failure_mutex);
            if (!failure) failure = std::current_exception();
        }
    };
    std::vector<std::thread> pool;
    pool.reserve(count - 1);
    for (std::size_t t = 1; t < count; ++t) {
        try {
            pool.emplace_back(run);
        } catch (const std::system_error&) {
            break;
        }
    }
    run();
    for (std::thread& t : pool) t.join();
    if (failure) std::rethrow_exception(failure);
}

}  // namespace imuwb::calib
