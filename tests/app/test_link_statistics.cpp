// SPDX-License-Identifier: GPL-3.0-or-later
// LinkPipeline's statistics of a board that stalls while its link stays up. Measured (a new
// user's walk): a MotionCal board that stopped writing mid-line left the GUI at "Rate 70 /s,
// connected" for as long as it was silent, and `record` / `replay --json` said nothing of its
// 4 s of silence ("outages": 0).
#include <gtest/gtest.h>

#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "imuwb/device/link_pipeline.h"

using imuwb::device::LinkPipeline;
using imuwb::device::StampedSample;

namespace {
constexpr std::int64_t kMs = 1'000'000;

void feedLine(LinkPipeline& p, std::int64_t host_ns, int n) {
    const std::string line = std::to_string(10 * n) + ",0,0,9.81,0,0,0,20,0,40\n";
    std::vector<StampedSample> out;
    p.feed(host_ns, {reinterpret_cast<const std::uint8_t*>(line.data()), line.size()}, out);
}
}  // namespace

TEST(LinkStatistics, AStalledBoardIsSaidToBeSilent) {
    LinkPipeline p("ascii", std::string{}, /*live=*/true);
    int n = 0;
    for (std::int64_t t = 0; t <= 2000 * kMs; t += 10 * kMs) feedLine(p, t, n++);
    const auto streaming = p.statistics(2005 * kMs);
    EXPECT_NEAR(streaming.samples_per_s, 100.0, 5.0);
    EXPECT_LT(streaming.silent_s, 0.01);
    // Four seconds without a byte: no rate, and how long it has been.
    const auto stalled = p.statistics(6000 * kMs);
    EXPECT_EQ(stalled.samples_per_s, 0.0);
    EXPECT_EQ(stalled.bytes_per_s, 0.0);
    EXPECT_NEAR(stalled.silent_s, 4.0, 1e-9);
    EXPECT_NEAR(stalled.longest_silence_s, 4.0, 1e-9);
    // It comes back: the silence is remembered as the longest between two arrivals.
    for (std::int64_t t = 6000 * kMs; t <= 7000 * kMs; t += 10 * kMs) feedLine(p, t, n++);
    const auto back = p.statistics(7000 * kMs);
    EXPECT_GT(back.samples_per_s, 50.0);
    EXPECT_NEAR(back.longest_silence_s, 4.0, 1e-9);
}

// A unit that sends its attitude alone (VectorNav $VNYPR): a session keeps attitudes with its
// samples, so these were dropped by the pipeline without a word (a new user saw a reference
// port with "0 samples" and nothing else). Now they are counted and the source says so.
TEST(LinkStatistics, AttitudesWithoutImuReadingsAreCountedAndSaid) {
    LinkPipeline p("vectornav", std::string{}, /*live=*/false);
    // $VNYPR,+010.000,-005.000,+002.000 with its 8-bit checksum (XOR of the bytes between $ and *).
    std::string body = "VNYPR,+010.000,-005.000,+002.000";
    unsigned x = 0;
    for (const char c : body) x ^= static_cast<unsigned char>(c);
    char line[64];
    std::snprintf(line, sizeof line, "$%s*%02X\r\n", body.c_str(), x);
    std::vector<StampedSample> out;
    for (int k = 0; k < 5; ++k)
        p.feed(k * 10 * kMs, {reinterpret_cast<const std::uint8_t*>(line), std::strlen(line)}, out);
    EXPECT_TRUE(out.empty());
    const auto s = p.statistics();
    EXPECT_EQ(s.references_not_kept, 5u);
    EXPECT_NE(s.source.find("5 attitudes came without IMU readings"), std::string::npos)
        << s.source;
}
