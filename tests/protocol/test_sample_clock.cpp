// SPDX-License-Identifier: GPL-3.0-or-later
// Session time for a stream without a board clock (MotionCal, VectorNav ASCII, plain ASCII).
// Measured: a 200 Hz board that writes ten lines back to back every 50 ms, read as a pty reads
// it (a burst split over several reads), gave 450 of 798 steps of 1 us and one step of the whole
// gap. A filter then sees dt = 0. (The first read of such a stream, before any rate is known,
// is still 0, 1e-6, 2e-6, ...: stampAll allows it.)
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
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

// ---- A stream with the board's own clock ----
//
// Measured (test_device_link reconnectsWhenTheBoardComesBack failed 3 runs in 15): a 200 Hz board
// unplugged after 1.5 s and another plugged in 0.5 s later, which the reader's one-second retry
// opened when its clock was past 0.5 s. Its clock went back by under a second, which was not
// taken as a restart: 200 samples were stamped 1 us apart and the 1.05 s outage vanished from
// the timeline.

namespace {

struct BoardSample {
    double board_s;
    double host_s;
};

// One board's samples at `rate_hz` from its clock `from_s` for `seconds`, each read alone when
// `latency_s` after it was made; made from host time `host_from_s`.
void appendBoard(std::vector<BoardSample>& out, double from_s, double seconds, double host_from_s,
                 double rate_hz = 200.0, double latency_s = 0.002) {
    const int n = static_cast<int>(std::lround(seconds * rate_hz));
    for (int k = 0; k < n; ++k)
        out.push_back({from_s + k / rate_hz, host_from_s + k / rate_hz + latency_s});
}

// The stamps; the link said it came back (LinkPipeline::linkState) before sample `reopened`.
std::vector<double> stampBoard(const std::vector<BoardSample>& samples,
                               std::size_t reopened = SIZE_MAX) {
    SampleClock clock;
    std::vector<double> t;
    for (std::size_t k = 0; k < samples.size(); ++k) {
        if (k == reopened) clock.linkReopened();
        t.push_back(clock.stamp(samples[k].board_s, samples[k].host_s, 0, 1));
    }
    return t;
}

// Every step but the one into sample `join` is the board's 5 ms, to `step_tolerance_s` (a double
// holds 1.7e9 s to 0.2 us); that one is `gap_s`.
void expectOneGap(const std::vector<double>& t, std::size_t join, double gap_s, double tolerance_s,
                  double step_tolerance_s = 1e-9) {
    for (std::size_t k = 1; k < t.size(); ++k)
        if (k != join) {
            ASSERT_NEAR(t[k] - t[k - 1], 0.005, step_tolerance_s) << "step into sample " << k;
        }
    EXPECT_NEAR(t[join] - t[join - 1], gap_s, tolerance_s);
}

}  // namespace

TEST(SampleClock, ABoardWhoseClockWentBackByLessThanASecondRestarted) {
    std::vector<BoardSample> s;
    appendBoard(s, 0.0, 1.5, 0.0);
    appendBoard(s, 0.7, 2.0, 2.55);  // the new board ran 0.7 s before the reader opened it
    for (std::size_t reopened : {std::size_t{300}, SIZE_MAX}) {  // live, and a .raw replay
        SCOPED_TRACE(reopened);
        expectOneGap(stampBoard(s, reopened), 300, 2.55 - 1.495, 1e-6);
    }
}

// A reconnect says the board may not be the same; its clock just under the last one (a new
// board read 1.45 s after it started) is a restart, not 10 samples 1 us apart.
TEST(SampleClock, AfterAReconnectAClockThatDoesNotGoOnIsANewBoards) {
    for (double new_clock_s : {1.45, 5.0}) {  // just under the old one; ahead, by less than
        SCOPED_TRACE(new_clock_s);            // the 10 s outage
        std::vector<BoardSample> s;
        appendBoard(s, 0.0, 1.5, 0.0);
        appendBoard(s, new_clock_s, 2.0, 11.5);
        expectOneGap(stampBoard(s, 300), 300, 11.5 - 1.495, 1e-6);
    }
}

// A board that ran on through the outage (a cable pulled between the adapter and a board on its
// own supply): its clock says how long, to the bit, whatever the host's latency.
TEST(SampleClock, AfterAReconnectAClockThatGoesOnIsKept) {
    std::vector<BoardSample> s;
    appendBoard(s, 0.0, 1.5, 0.0, 200.0, 0.002);
    appendBoard(s, 2.5, 2.0, 2.5, 200.0, 0.030);  // a slower read after the reconnect
    expectOneGap(stampBoard(s, 300), 300, 2.5 - 1.495, 1e-9);
}

// A board clock that leaps ahead of the host's (MAVLink's time_usec is boot time or Unix time:
// an autopilot switches when it has GPS time; a clock back to 30 s): the host says how long it
// was, not 1.7e9 s.
TEST(SampleClock, AClockThatLeapsAheadOfTheHostIsANewOne) {
    for (double leap_to_s : {30.0, 1.7e9}) {
        SCOPED_TRACE(leap_to_s);
        std::vector<BoardSample> s;
        appendBoard(s, 100.0, 1.5, 0.0);
        appendBoard(s, leap_to_s, 2.0, 1.5);
        expectOneGap(stampBoard(s), 300, 0.005, 1e-6, 1e-6);
    }
}

// Neither rule may take a board's bursts for restarts: one second's 200 samples read at once,
// the first of each waiting a second, and the clock's jitter of a millisecond back and forth.
TEST(SampleClock, BurstsAndJitterOfABoardClockAreNoRestart) {
    std::vector<BoardSample> s;
    for (int k = 0; k < 2000; ++k) {
        const double made = 0.005 * k;
        s.push_back({made, std::floor(made) + 1.0 + 1e-4});
    }
    std::vector<double> t = stampBoard(s);
    for (std::size_t k = 1; k < t.size(); ++k) ASSERT_NEAR(t[k] - t[k - 1], 0.005, 1e-9) << k;
    s.clear();
    appendBoard(s, 0.0, 3.0, 0.0);
    for (std::size_t k = 0; k < s.size(); k += 7) s[k].board_s -= 0.008;  // stamped early
    t = stampBoard(s);
    EXPECT_NEAR(t.back() - t.front(), s.back().board_s - s.front().board_s, 1e-9);
}

// The review of the rules above: within a read the host's time stands still. A 1 Hz board's two
// lines in one read, and the 50 frames MAVLink's decoder holds while it chooses the IMU message
// (25 s of a 2 Hz stream, released together), were taken for a clock that leapt ahead and
// stamped 1 us apart.
TEST(SampleClock, SamplesSecondsApartInOneReadAreNoNewClock) {
    SampleClock slow;
    std::vector<double> t;
    for (int k = 0; k < 20; ++k)  // two lines a read, every 2 s
        t.push_back(slow.stamp(k, 2.0 * (k / 2) + 1.01, k % 2, 2));
    for (std::size_t k = 1; k < t.size(); ++k) ASSERT_NEAR(t[k] - t[k - 1], 1.0, 1e-9) << k;
    SampleClock held;
    t.clear();
    for (int k = 0; k < 50; ++k) t.push_back(held.stamp(0.5 * k, 25.01, k, 50));
    for (int k = 50; k < 60; ++k) t.push_back(held.stamp(0.5 * k, 0.5 * k + 0.01, 0, 1));
    for (std::size_t k = 1; k < t.size(); ++k) ASSERT_NEAR(t[k] - t[k - 1], 0.5, 1e-9) << k;
    // But a leap in the middle of a read (time_usec turning Unix at 1 kHz, four frames a read)
    // is one all the same: the review found it kept, every later stamp 1.7e9 s on.
    SampleClock fast;
    t.clear();
    for (int k = 0; k < 400; ++k) {
        const double made = k < 202 ? 10.0 + 0.001 * k : 1.7e9 + 0.001 * k;
        t.push_back(fast.stamp(made, 0.004 * (k / 4) + 0.0041, k % 4, 4));
    }
    for (std::size_t k = 1; k < t.size(); ++k)
        ASSERT_NEAR(t[k] - t[k - 1], 0.001, k == 202 ? 0.01 : 1e-6) << k;
}

// A board played 4 times faster than real time (the demo's --board-speed 4, a replay at speed)
// in reads 2-150 ms apart: its clock steps four times the host's, and is still one clock
// (held against 0.25 s, a 100 ms wait was a new clock; the two-device demo's reference aligned
// at 10 406 ppm).
TEST(SampleClock, ABoardPlayedFasterThanRealTimeKeepsItsClock) {
    SampleClock clock;
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> wait(0.002, 0.15);
    std::vector<double> t;
    double host = 0.0, board = 0.0;
    for (int read = 0; read < 300; ++read) {
        host += wait(rng);
        const int count = 1 + static_cast<int>(host * 800.0) - static_cast<int>(board * 200.0);
        for (int i = 0; i < count; ++i) {
            board += 0.005;
            t.push_back(clock.stamp(board, host, static_cast<std::size_t>(i),
                                    static_cast<std::size_t>(count)));
        }
    }
    for (std::size_t k = 1; k < t.size(); ++k) ASSERT_NEAR(t[k] - t[k - 1], 0.005, 1e-9) << k;
}
