// SPDX-License-Identifier: GPL-3.0-or-later
// Aligning a reference device with the board (issue 16, points 3 and 4): a simulated tumble seen
// (and a brisk hand-held wiggle) by the board and by a reference mounted at a known rotation, on
// its own clock (an offset, a drift, its own rate and noise). The clock is recovered within 1 ms,
// the mounting within 0.1 deg, the earth frames' heading offset within 0.1 deg; motion about one
// axis and a still pair are refused with the reason.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "imuwb/calib/clock_alignment.h"
#include "imuwb/calib/mounting_alignment.h"
#include "imuwb/sim/trajectory.h"

using namespace imuwb;
using namespace imuwb::calib;

namespace {
constexpr double kDeg = std::numbers::pi / 180.0;

// What the alignment asks a user for: the two devices turned together briskly about all their
// axes (0.4-2.1 Hz, up to ~3 rad/s), as by hand.
struct Wiggle final : sim::Trajectory {
    static Quat attitudeAt(double t) {
        const double two_pi = 2.0 * std::numbers::pi;
        return quatFromEuler(
            {0.6 * std::sin(two_pi * 0.9 * t), 0.5 * std::sin(two_pi * 1.3 * t + 1.0),
             1.0 * std::sin(two_pi * 0.4 * t + 2.0) + 0.3 * std::sin(two_pi * 2.1 * t)});
    }
    sim::MotionState at(double t) const override {
        sim::MotionState m;
        m.attitude = attitudeAt(t);
        m.rate_radps = sim::bodyRateOf(&Wiggle::attitudeAt, t);
        return m;
    }
    double defaultDuration_s() const override { return 30.0; }
};

struct Pair {
    RateSeries board, reference;
    std::vector<Quat> board_attitude, reference_attitude;  // at the reference's samples
};

// The board at 400 Hz; the reference at 200 Hz on its clock t_r = t_b + offset + drift t_b,
// mounted so that omega_board = R omega_reference, its earth frame turned by `heading` in yaw.
Pair simulate(const sim::Trajectory& motion, double seconds, const Quat& R, double offset_s,
              double drift, double heading_rad, unsigned seed) {
    std::mt19937 rng(seed);
    std::normal_distribution<double> noise(0.0, 0.005);
    auto n3 = [&] { return Vec3(noise(rng), noise(rng), noise(rng)); };
    Pair p;
    for (double t = 0.0; t <= seconds; t += 1.0 / 400.0) {
        p.board.t_s.push_back(t);
        p.board.rate_radps.push_back(motion.at(t).rate_radps + n3());
    }
    const Quat H(Eigen::AngleAxisd(heading_rad, Vec3::UnitZ()));
    for (double t_r = offset_s; t_r <= seconds + offset_s; t_r += 1.0 / 200.0) {
        const double t_b = (t_r - offset_s) / (1.0 + drift);
        const sim::MotionState m = motion.at(t_b);
        p.reference.t_s.push_back(t_r);
        p.reference.rate_radps.push_back(R.conjugate() * m.rate_radps + n3());
        p.board_attitude.push_back(m.attitude);
        p.reference_attitude.push_back(H * m.attitude * R);
    }
    return p;
}
}  // namespace

TEST(ClockAndMounting, RecoversTheClockTheMountingAndTheHeading) {
    const Wiggle wiggle;
    const Quat R = Quat(Eigen::AngleAxisd(12.0 * kDeg, Vec3(0.3, -0.5, 0.8).normalized()));
    const double offset = 0.0373, drift = 80e-6, heading = 7.5 * kDeg;
    const Pair p = simulate(wiggle, 40.0, R, offset, drift, heading, 1);

    // From |omega| alone (no mounting known) the clock is already close; with the mounting
    // the rate vectors sharpen it (alignReference).
    const auto rough = estimateClockAlignment(p.board, p.reference);
    ASSERT_TRUE(std::holds_alternative<ClockAlignment>(rough)) << std::get<std::string>(rough);
    EXPECT_NEAR(std::get<ClockAlignment>(rough).offset_s, offset, 0.005);

    const auto aligned = alignReference(p.board, p.reference);
    ASSERT_TRUE(std::holds_alternative<ReferenceAlignment>(aligned))
        << std::get<std::string>(aligned);
    const ClockAlignment& c = std::get<ReferenceAlignment>(aligned).clock;
    // At the first window's centre the true offset is offset + drift t0.
    EXPECT_NEAR(c.offset_s, offset + drift * c.t0_s, 1e-3);
    EXPECT_NEAR(c.drift, drift, 20e-6);
    EXPECT_GE(c.windows_used, 3u);
    EXPECT_GT(c.offset_sigma_s, 0.0);
    EXPECT_LT(c.offset_sigma_s, 1e-3);
    std::printf(
        "clock: offset %.3f ms (sigma %.3f), drift %.1f ppm (sigma %.1f), %zu of %zu windows\n",
        1e3 * c.offset_s, 1e3 * c.offset_sigma_s, 1e6 * c.drift, 1e6 * c.drift_sigma,
        c.windows_used, c.windows);

    const MountingAlignment& m = std::get<ReferenceAlignment>(aligned).mounting;
    const double error_deg = m.reference_to_board.angularDistance(R) / kDeg;
    std::printf("mounting: error %.4f deg, sigma (%.4f, %.4f, %.4f) deg, %zu pairs\n", error_deg,
                m.sigma_rad.x() / kDeg, m.sigma_rad.y() / kDeg, m.sigma_rad.z() / kDeg, m.pairs);
    EXPECT_LT(error_deg, 0.1);
    EXPECT_LT(m.sigma_rad.maxCoeff() / kDeg, 0.1);
    EXPECT_GT(m.sigma_rad.minCoeff(), 0.0);

    const auto h =
        estimateHeadingOffset(p.board_attitude, p.reference_attitude, m.reference_to_board);
    ASSERT_TRUE(std::holds_alternative<HeadingOffset>(h));
    EXPECT_NEAR(std::get<HeadingOffset>(h).offset_rad / kDeg, heading / kDeg, 0.1);
    // The aligned reference is the board's attitude again.
    double worst = 0.0;
    for (std::size_t k = 0; k < p.board_attitude.size(); k += 50)
        worst = std::max(worst, alignedReference(p.reference_attitude[k], m.reference_to_board,
                                                 std::get<HeadingOffset>(h).offset_rad)
                                    .angularDistance(p.board_attitude[k]));
    EXPECT_LT(worst / kDeg, 0.15);
}

// A slow tumble (rates of 0.1-1 rad/s that change over seconds) pins the clock down far less
// well; what counts is that the sigma says so: the error is within three of them.
TEST(ClockAndMounting, ASlowMotionGivesAWiderButHonestClock) {
    const auto tumble = sim::makeTrajectory("tumble", 3);
    const Quat R = Quat(Eigen::AngleAxisd(30.0 * kDeg, Vec3(1.0, 1.0, 0.0).normalized()));
    for (unsigned seed : {1u, 2u, 3u}) {
        const Pair p = simulate(*tumble, 60.0, R, 0.0373, 0.0, 0.0, seed);
        const auto a = alignReference(p.board, p.reference);
        ASSERT_TRUE(std::holds_alternative<ReferenceAlignment>(a)) << std::get<std::string>(a);
        const ClockAlignment& c = std::get<ReferenceAlignment>(a).clock;
        std::printf("tumble seed %u: offset error %.2f ms, sigma %.2f ms\n", seed,
                    1e3 * (c.offset_s - 0.0373), 1e3 * c.offset_sigma_s);
        EXPECT_LT(std::abs(c.offset_s - 0.0373), 3.0 * c.offset_sigma_s + 1e-4);
        EXPECT_LT(
            std::get<ReferenceAlignment>(a).mounting.reference_to_board.angularDistance(R) / kDeg,
            0.1);
    }
}

TEST(ClockAndMounting, RatesFromAttitudesMatchTheGyro) {
    const auto tumble = sim::makeTrajectory("tumble", 5);
    std::vector<double> t;
    std::vector<Quat> q;
    for (double s = 0.0; s < 20.0; s += 0.01) {
        t.push_back(s);
        q.push_back(tumble->at(s).attitude);
    }
    const RateSeries r = ratesFromAttitudes(t, q);
    ASSERT_EQ(r.t_s.size(), t.size() - 1);
    double worst = 0.0;
    for (std::size_t k = 0; k < r.t_s.size(); k += 10)
        worst = std::max(worst, (r.rate_radps[k] - tumble->at(r.t_s[k]).rate_radps).norm());
    EXPECT_LT(worst, 0.01);
}

TEST(ClockAndMounting, DegenerateMotionIsRefusedWithTheReason) {
    // Still: no clock.
    const auto still = sim::makeTrajectory("static", 1);
    const Pair quiet = simulate(*still, 40.0, Quat::Identity(), 0.01, 0.0, 0.0, 2);
    const auto clock = estimateClockAlignment(quiet.board, quiet.reference);
    ASSERT_TRUE(std::holds_alternative<std::string>(clock));
    EXPECT_NE(std::get<std::string>(clock).find("too little motion"), std::string::npos)
        << std::get<std::string>(clock);

    // Turning about one axis only: the clock is found, the mounting refused.
    struct Spin final : sim::Trajectory {
        sim::MotionState at(double t) const override {
            sim::MotionState m;
            const double rate = 1.5 * std::sin(0.7 * t) + 0.8 * std::sin(2.3 * t);
            m.rate_radps = Vec3(0, 0, rate);
            m.attitude = Quat(Eigen::AngleAxisd(
                -1.5 / 0.7 * std::cos(0.7 * t) - 0.8 / 2.3 * std::cos(2.3 * t), Vec3::UnitZ()));
            return m;
        }
        double defaultDuration_s() const override { return 40.0; }
    } spin;
    const Pair p =
        simulate(spin, 40.0, Quat(Eigen::AngleAxisd(0.2, Vec3::UnitX())), 0.02, 0.0, 0.0, 3);
    const auto c = estimateClockAlignment(p.board, p.reference);
    ASSERT_TRUE(std::holds_alternative<ClockAlignment>(c)) << std::get<std::string>(c);
    const auto m = estimateMounting(p.board, p.reference, std::get<ClockAlignment>(c));
    ASSERT_TRUE(std::holds_alternative<std::string>(m));
    EXPECT_NE(std::get<std::string>(m).find("one axis"), std::string::npos)
        << std::get<std::string>(m);
    const auto both = alignReference(p.board, p.reference);
    ASSERT_TRUE(std::holds_alternative<std::string>(both));
    EXPECT_EQ(std::get<std::string>(both).rfind("mounting: ", 0), 0u);

    // Too short an overlap.
    const Pair brief =
        simulate(*sim::makeTrajectory("tumble", 1), 5.0, Quat::Identity(), 0.0, 0.0, 0.0, 4);
    const auto short_clock = estimateClockAlignment(brief.board, brief.reference);
    ASSERT_TRUE(std::holds_alternative<std::string>(short_clock));
    EXPECT_NE(std::get<std::string>(short_clock).find("overlap"), std::string::npos);
}

// Gyros report the mean rate over the interval that ends at each sample (frames.h; the
// simulator's board does). Stamped at the sample, a 200 Hz board and a 100 Hz reference came
// out 2.5 ms apart with no offset at all (half the difference of their intervals), which scored
// a perfect filter 0.68 deg off through a pty (test_device_link). ratesFromGyro stamps each rate
// at its interval's midpoint and bridges no gap.
TEST(ClockAndMounting, GyroRatesAreStampedAtTheirIntervalsMidpoint) {
    const Wiggle wiggle;
    auto meanRateGyro = [&](double rate_hz, double offset_s) {
        std::vector<double> t;
        std::vector<Vec3> gyro;
        for (int k = 0; k <= static_cast<int>(40.0 * rate_hz); ++k) {
            const double t_r = offset_s + k / rate_hz;  // own clock
            const double t_b = t_r - offset_s;          // the board's
            if (k == 400) continue;                     // a lost sample
            const Eigen::AngleAxisd step(Wiggle::attitudeAt(t_b - 1.0 / rate_hz).conjugate() *
                                         Wiggle::attitudeAt(t_b));
            t.push_back(t_r);
            gyro.push_back(step.axis() * step.angle() * rate_hz);
        }
        return std::make_pair(t, gyro);
    };
    const auto [tb, gb] = meanRateGyro(200.0, 0.0);
    const auto [tr, gr] = meanRateGyro(100.0, 0.0214);
    const RateSeries board = ratesFromGyro(tb, gb), reference = ratesFromGyro(tr, gr);
    ASSERT_EQ(board.t_s.size(), tb.size());
    EXPECT_NEAR(board.t_s[1], tb[1] - 0.0025, 1e-12);
    // The sample after a lost one still averaged over one interval of the device's own.
    EXPECT_NEAR(tb[400] - tb[399], 0.01, 1e-9);
    EXPECT_NEAR(board.t_s[400], tb[400] - 0.0025, 1e-12);
    const auto aligned = alignReference(board, reference);
    ASSERT_TRUE(std::holds_alternative<ReferenceAlignment>(aligned))
        << std::get<std::string>(aligned);
    const ClockAlignment& c = std::get<ReferenceAlignment>(aligned).clock;
    EXPECT_NEAR(c.offset_s, 0.0214, 1e-4);

    // Nor is a gap of seconds (a reconnect) an interval.
    std::vector<double> t_gap = tb;
    for (std::size_t k = 1000; k < t_gap.size(); ++k) t_gap[k] += 3.0;
    const RateSeries gapped = ratesFromGyro(t_gap, gb);
    EXPECT_NEAR(gapped.t_s[1000], t_gap[1000] - 0.0025, 1e-12);
}

// Measured: two devices recorded together for 20 s were refused ("no window of 1 could be used:
// outside the reference's data") where 45 s aligned. Both series started at -0.005 s; the one
// window started exactly a lag's search before the reference's first time, and 0.995 - 1.0
// rounded to a hair before -0.005. An overlap of one window is enough, wherever it starts.
TEST(ClockAndMounting, AnOverlapOfOneWindowIsUsedWhereverTheSeriesStart) {
    const Wiggle wiggle;
    for (const double start : {-0.005, 0.0, 0.1, 1234.567}) {
        std::vector<double> t;
        std::vector<Vec3> gyro;
        for (int k = 0; k <= 2040; ++k) {
            t.push_back(start + 0.005 + k * 0.01);  // stamped at the interval's end
            gyro.push_back(wiggle.at(t.back() - start).rate_radps);
        }
        const RateSeries board = ratesFromGyro(t, gyro), reference = ratesFromGyro(t, gyro);
        ASSERT_NEAR(board.t_s.front(), start, 1e-9);
        const auto clock = estimateClockAlignment(board, reference);
        ASSERT_TRUE(std::holds_alternative<ClockAlignment>(clock))
            << "start " << start << ": " << std::get<std::string>(clock);
        const ClockAlignment& c = std::get<ClockAlignment>(clock);
        EXPECT_EQ(c.windows_used, c.windows) << "start " << start;
        EXPECT_NEAR(c.offset_s, 0.0, 1e-4);
    }
}
