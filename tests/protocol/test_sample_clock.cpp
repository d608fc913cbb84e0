// SPDX-License-Identifier: GPL-3.0-or-later
// Session time for a stream without a board clock (MotionCal, VectorNav ASCII, plain ASCII).
// Measured: a 200 Hz board that writes ten lines back to back every 50 ms, read as a pty reads
// it (a burst split over several reads), gave 450 of 798 steps of 1 us and one step of the whole
// gap. A filter then sees dt = 0. (The first read of such a stream, before any rate is known,
// is still 0, 1e-6, 2e-6, ...: stampAll allows it.)
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "imuwb/device/sample_clock.h"

using imuwb::device::SampleClock;

namespace {

struct Read {
    double host_s;
    std::size_t count;
};

// The stamps of `reads`, in order; checks on the way that none is later than its arrival and
// that time never stands still.
std::vector<double> stampAll(const std::vector<Read>& reads) {
    SampleClock clock;
    std::vector<double> t;
    const double origin = reads.front().host_s;
    for (const Read& r : reads) {
        for (std::size_t i = 0; i < r.count; ++i) {
            t.push_back(clock.stamp(NAN, r.host_s, i, r.count));
            EXPECT_LE(t.back(), r.host_s - origin + 1e-5);  // the first read: 1 us apart
            if (t.size() > 1) {
                EXPECT_GT(t.back(), t[t.size() - 2]);
            }
        }
    }
    return t;
}

double median(std::vector<double> v) {
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    return v[v.size() / 2];
}

// Steps after the first `skip_s` seconds.
std::vector<double> steps(const std::vector<double>& t, double skip_s) {
    std::vector<double> d;
    for (std::size_t k = 1; k < t.size(); ++k)
        if (t[k - 1] >= skip_s) d.push_back(t[k] - t[k - 1]);
    return d;
}

// The steps after the first second are the board's period, but for fewer than one in
// `allowed_one_in` that are more than 30 % off it.
void expectRegular(const std::vector<Read>& reads, double period, long allowed_one_in) {
    const std::vector<double> d = steps(stampAll(reads), 1.0);
    EXPECT_NEAR(median(d), period, 0.02 * period);
    const auto off = std::count_if(d.begin(), d.end(),
                                   [&](double x) { return std::abs(x - period) > 0.3 * period; });
    EXPECT_LT(off, static_cast<long>(d.size()) / allowed_one_in);
}

// A 200 Hz board writing ten lines at a time every 50 ms (2 ms of jitter), which a pty hands
// over in reads of 3, 3 and 4, 0.1 ms apart; 200 bursts, with `gap_s` more before the 101st.
std::vector<Read> burstsSplitOverReads(unsigned seed, double gap_s) {
    std::vector<Read> reads;
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> jitter(0.0, 0.002);
    for (int burst = 0; burst < 200; ++burst) {
        const double sent = 0.05 * (burst + 1) + (burst >= 100 ? gap_s : 0.0) + jitter(rng);
        reads.push_back({sent, 3});
        reads.push_back({sent + 1e-4, 3});
        reads.push_back({sent + 2e-4, 4});
    }
    return reads;
}

}  // namespace

TEST(SampleClock, ABurstSplitOverReadsKeepsTheBoardsSteps) {
    const double period = 0.005;
    const std::vector<double> t = stampAll(burstsSplitOverReads(3, 0.0));
    ASSERT_EQ(t.size(), 2000u);
    const std::vector<double> d = steps(t, 1.0);
    EXPECT_NEAR(median(d), period, 0.02 * period);
    const auto tiny = std::count_if(d.begin(), d.end(), [&](double x) { return x < 0.5 * period; });
    const auto long_ = std::count_if(d.begin(), d.end(), [&](double x) { return x > 2 * period; });
    EXPECT_LT(tiny, static_cast<long>(d.size() / 50)) << "steps under 2.5 ms";
    EXPECT_EQ(long_, 0) << "steps over 10 ms";
    // The timeline keeps the host's pace: 10 s of bursts span 10 s.
    EXPECT_NEAR(t.back() - t.front(), 9.995, 0.06);
}

TEST(SampleClock, OneLinePerReadWithJitterIsRegular) {
    const double period = 0.01;
    std::vector<Read> reads;
    std::mt19937 rng(5);
    std::exponential_distribution<double> latency(1.0 / 0.003);  // USB-serial: a few ms, a tail
    for (int k = 0; k < 1000; ++k) reads.push_back({k * period + latency(rng), 1});
    std::sort(reads.begin(), reads.end(),
              [](const Read& a, const Read& b) { return a.host_s < b.host_s; });
    expectRegular(reads, period, 20);
}

// An FTDI adapter's 16 ms latency timer: a 1 kHz board's lines arrive 16 at a time, sometimes
// split where the timer fell.
TEST(SampleClock, ALatencyTimersPacketsKeepTheBoardsSteps) {
    const double period = 0.001;
    std::vector<Read> reads;
    std::mt19937 rng(7);
    std::uniform_int_distribution<int> split(0, 16);
    for (int k = 0; k < 600; ++k) {
        const double sent = 0.016 * (k + 1) + 1e-4 * (k % 3);
        const int first = split(rng);
        if (first > 0) reads.push_back({sent, static_cast<std::size_t>(first)});
        if (first < 16) reads.push_back({sent + 5e-5, static_cast<std::size_t>(16 - first)});
    }
    expectRegular(reads, period, 50);
}

// The review: after a gap the rate was counted over it (T doubled by a 2 s gap at 100 Hz), the
// stamps ran ahead and were cut back onto the arrivals: 453 of 800 steps of 1 us for 4 s.
TEST(SampleClock, BurstsAfterAGapKeepTheBoardsSteps) {
    const double period = 0.005;
    const std::vector<double> t = stampAll(burstsSplitOverReads(11, 2.0));
    std::vector<double> after;
    for (std::size_t k = 1001; k < t.size(); ++k) after.push_back(t[k] - t[k - 1]);
    EXPECT_NEAR(median(after), period, 0.02 * period);
    const auto tiny =
        std::count_if(after.begin(), after.end(), [&](double x) { return x < 0.5 * period; });
    EXPECT_LT(tiny, static_cast<long>(after.size() / 50));
    EXPECT_NEAR(t[1000] - t[999], 2.0, 0.06);  // the gap stays a gap
}

// A board whose rate is changed (a command, a new firmware setting): the rate's window follows
// within its length.
TEST(SampleClock, ARateChangeIsFollowed) {
    std::vector<Read> reads;
    std::mt19937 rng(13);
    std::uniform_real_distribution<double> latency(0.0, 0.002);
    for (int k = 0; k < 1000; ++k) reads.push_back({0.01 * k + latency(rng), 1});  // 100 Hz
    for (int k = 0; k < 4000; ++k) reads.push_back({10.0 + 0.0025 * k + latency(rng), 1});
    std::sort(reads.begin(), reads.end(),
              [](const Read& a, const Read& b) { return a.host_s < b.host_s; });
    const std::vector<double> t = stampAll(reads);
    std::vector<double> settled;
    for (std::size_t k = 1000 + 2400; k < t.size(); ++k) settled.push_back(t[k] - t[k - 1]);
    EXPECT_NEAR(median(settled), 0.0025, 0.02 * 0.0025);
    EXPECT_NEAR(t.back() - t[1000], 9.9975, 0.01);
}

// Samples lost on the way (an outage, a buffer overrun) leave a gap of host time in the timeline:
// the stamps do not fall behind the arrivals by it.
TEST(SampleClock, AGapInTheStreamStaysAGap) {
    std::vector<Read> reads;
    for (int k = 0; k < 500; ++k) reads.push_back({k * 0.01, 1});
    for (int k = 0; k < 500; ++k) reads.push_back({7.0 + k * 0.01, 1});
    const std::vector<double> t = stampAll(reads);
    EXPECT_NEAR(t[500] - t[499], 2.01, 0.3);
    EXPECT_NEAR(t.back() - t.front(), 11.99, 0.05);
}
