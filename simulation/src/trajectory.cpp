// SPDX-License-Identifier: GPL-3.0-or-later
#include "imuwb/sim/trajectory.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <numbers>
#include <random>
#include <stdexcept>
#include <utility>

#include "multirotor_flight.h"

namespace imuwb::sim {

namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kDeg = kPi / 180.0;
constexpr double kG = kStandardGravity_mps2;

// C1-smooth 0 -> 1 over [0, 1].
double smoothstep(double x) {
    x = std::clamp(x, 0.0, 1.0);
    return x * x * (3.0 - 2.0 * x);
}

// Time warp that starts still and reaches unit speed after `ramp` seconds from `start`:
// u'(t) = smoothstep-like ramp, so rates and accelerations start from zero.
double warpedTime(double t, double start, double ramp) {
    if (t <= start) return 0.0;
    const double x = t - start;
    if (x >= ramp) return x - 0.5 * ramp;
    return x * x / (2.0 * ramp);
}

// A smooth pseudo-random signal: a few sines with seeded frequencies and phases, unit RMS.
class SmoothNoise {
  public:
    SmoothNoise(std::mt19937_64& rng, double min_hz, double max_hz, int terms = 4) {
        std::uniform_real_distribution<double> f(min_hz, max_hz), p(0.0, 2.0 * kPi);
        for (int i = 0; i < terms; ++i) parts_.push_back({f(rng), p(rng)});
        scale_ = std::sqrt(2.0 / terms);
    }
    double operator()(double t) const {
        double s = 0.0;
        for (const auto& [hz, phase] : parts_) s += std::sin(2.0 * kPi * hz * t + phase);
        return scale_ * s;
    }

  private:
    std::vector<std::pair<double, double>> parts_;
    double scale_ = 1.0;
};

using AttitudeFn = std::function<Quat(double)>;
// Specific force in the body frame from the time and the attitude.
using ForceFn = std::function<Vec3(double, const Quat&)>;

class AnalyticTrajectory final : public Trajectory {
  public:
    AnalyticTrajectory(AttitudeFn attitude, ForceFn force, double duration_s)
        : attitude_(std::move(attitude)), force_(std::move(force)), duration_s_(duration_s) {}

    MotionState at(double t) const override {
        MotionState m;
        m.attitude = attitude_(t).normalized();
        m.rate_radps = bodyRateOf(attitude_, t);
        m.specific_force_mps2 = force_(t, m.attitude);
        return m;
    }
    double defaultDuration_s() const override { return duration_s_; }

  private:
    AttitudeFn attitude_;
    ForceFn force_;
    double duration_s_;
};

Vec3 restForce(double, const Quat& q) { return specificForceAtRest_mps2(q); }

Quat euler(double roll, double pitch, double yaw) { return quatFromEuler({roll, pitch, yaw}); }

std::unique_ptr<Trajectory> staticBoard(double duration_s) {
    const Quat q = euler(2.0 * kDeg, -3.0 * kDeg, 30.0 * kDeg);
    return std::make_unique<AnalyticTrajectory>([q](double) { return q; }, restForce, duration_s);
}

// Slow rotation through all orientations after a 2 s still start: roll turns continuously,
// pitch swings +-69 deg, yaw turns, so the field and gravity sweep the whole sphere in the
// body frame.
std::unique_ptr<Trajectory> tumble(std::mt19937_64& rng) {
    std::uniform_real_distribution<double> phase(0.0, 2.0 * kPi);
    const double p1 = phase(rng), p2 = phase(rng);
    auto attitude = [=](double t) {
        const double u = warpedTime(t, 2.0, 2.0);
        return euler(0.45 * u + 0.3 * std::sin(0.7 * u + p1), 1.2 * std::sin(0.13 * u),
                     0.3 * u + 0.5 * std::sin(0.23 * u + p2));
    };
    return std::make_unique<AnalyticTrajectory>(attitude, restForce, 120.0);
}

// What the reference alignment asks of a user (clock_alignment.h): the board and the reference
// held together and turned briskly by hand about all their axes, 0.4-2.1 Hz, up to ~3 rad/s,
// after a 2 s still start; the phases vary with the seed. The wiggle fades in over 1 s and out
// over the last 3 s to the level pose it started from, so the board's loop (command_board)
// is continuous: a jump at the wrap, which no hand makes, left the filters off for seconds.
std::unique_ptr<Trajectory> alignWiggle(std::mt19937_64& rng) {
    std::uniform_real_distribution<double> phase(0.0, 2.0 * kPi);
    const double p1 = phase(rng), p2 = phase(rng), p3 = phase(rng);
    constexpr double kLength_s = 60.0;
    auto attitude = [=](double t) {
        auto smooth = [](double x) {
            x = std::clamp(x, 0.0, 1.0);
            return x * x * (3.0 - 2.0 * x);
        };
        const double envelope = smooth(t - 2.0) * smooth((kLength_s - 1.0 - t) / 3.0);
        const double w = 2.0 * kPi;
        return euler(envelope * 0.6 * std::sin(w * 0.9 * t + p1),
                     envelope * 0.5 * std::sin(w * 1.3 * t + p2),
                     envelope * (1.0 * std::sin(w * 0.4 * t + p3) + 0.3 * std::sin(w * 2.1 * t)));
    };
    return std::make_unique<AnalyticTrajectory>(attitude, restForce, kLength_s);
}

// Still poses joined by smooth rotations: the six faces and eight tilted poses, 4 s each,
// 2 s between them.
std::unique_ptr<Trajectory> sixPose() {
    std::vector<Quat> poses = {
        euler(0, 0, 0),
        euler(kPi, 0, 0),
        euler(0, 0.5 * kPi, 0),
        euler(0, -0.5 * kPi, 0),
        euler(0.5 * kPi, 0, 0),
        euler(-0.5 * kPi, 0, 0),
        euler(0.25 * kPi, 0.25 * kPi, 0.3),
        euler(-0.25 * kPi, 0.25 * kPi, 1.1),
        euler(0.25 * kPi, -0.25 * kPi, 2.0),
        euler(-0.25 * kPi, -0.25 * kPi, -0.6),
        euler(0.75 * kPi, 0.25 * kPi, 0.8),
        euler(-0.75 * kPi, 0.25 * kPi, -1.5),
        euler(0.75 * kPi, -0.25 * kPi, 2.6),
        euler(-0.75 * kPi, -0.25 * kPi, -2.2),
    };
    constexpr double hold = 4.0, move = 2.0;
    const double duration = poses.size() * hold + (poses.size() - 1) * move;
    auto attitude = [poses](double t) {
        const double period = hold + move;
        const auto i = static_cast<std::size_t>(std::max(0.0, t) / period);
        if (i + 1 >= poses.size()) return poses.back();
        const double x = t - i * period;
        if (x <= hold) return poses[i];
        return poses[i].slerp(smoothstep((x - hold) / move), poses[i + 1]);
    };
    return std::make_unique<AnalyticTrajectory>(attitude, restForce, duration);
}

// Ye, Du, Wang (2012) Fig. 3: the board held at a constant attitude and pushed back and forth
// on a table with 0.3-0.5 g, about 1 Hz, between still periods at the start and the end.
std::unique_ptr<Trajectory> paperLinearAccel(std::mt19937_64& rng) {
    std::uniform_real_distribution<double> phase(0.0, 2.0 * kPi);
    const double p = phase(rng);
    const Quat q = euler(0.0, 0.0, 30.0 * kDeg);
    const Vec3 direction = q * Vec3::UnitX();  // pushed along the board's X axis
    auto force = [=](double t, const Quat& att) {
        const double envelope = smoothstep(t - 5.0) * smoothstep(55.0 - t);
        const double amplitude = (0.4 + 0.1 * std::sin(2.0 * kPi * t / 7.3 + p)) * kG;
        const Vec3 a_ned = envelope * amplitude * std::sin(2.0 * kPi * 1.0 * t) * direction;
        return Vec3(att.conjugate() * (a_ned - gravityNed_mps2()));
    };
    return std::make_unique<AnalyticTrajectory>([q](double) { return q; }, force, 60.0);
}

// Ye, Du, Wang (2012) Fig. 2 profile for a multirotor: still on the ground, 2-15 s
// accelerating flight (nose down), 15-20 s braking, 20-60 s hover with gusts. The rotors'
// thrust is along -Z body and holds altitude, so the accelerometer reads thrust plus the
// gusts' drag, not gravity's direction.
std::unique_ptr<Trajectory> hover(std::mt19937_64& rng) {
    const SmoothNoise roll_gust(rng, 0.2, 1.2), pitch_gust(rng, 0.2, 1.2),
        yaw_drift(rng, 0.02, 0.1);
    const SmoothNoise wind_n(rng, 0.1, 0.8), wind_e(rng, 0.1, 0.8);
    auto attitude = [=](double t) {
        const double flight = smoothstep((t - 2.0) / 1.5) - smoothstep((t - 14.0) / 2.0);
        const double braking = smoothstep((t - 14.0) / 2.0) - smoothstep((t - 19.0) / 1.0);
        const double gusty = smoothstep((t - 20.0) / 2.0);
        const double pitch =
            -12.0 * kDeg * flight + 8.0 * kDeg * braking + gusty * 3.0 * kDeg * pitch_gust(t);
        const double roll =
            2.0 * kDeg * std::sin(0.9 * t) * flight + gusty * 3.0 * kDeg * roll_gust(t);
        const double yaw = 40.0 * kDeg + 10.0 * kDeg * yaw_drift(t) * smoothstep((t - 2.0) / 2);
        return euler(roll, pitch, yaw);
    };
    auto force = [=](double t, const Quat& att) {
        if (t < 2.0) return restForce(t, att);
        const Vec3 down_body = att.conjugate() * Vec3::UnitZ();
        const double thrust = kG / std::max(0.2, down_body.z());  // holds altitude
        const double gusty = smoothstep((t - 20.0) / 2.0);
        const Vec3 drag_ned = gusty * 0.8 * Vec3(wind_n(t), wind_e(t), 0.0);
        return Vec3(Vec3(0.0, 0.0, -thrust) + att.conjugate() * drag_ned);
    };
    return std::make_unique<AnalyticTrajectory>(attitude, force, 60.0);
}

// Scenarios played one after another, joined by smooth turns of `kTurn` seconds (at rest:
// the turns are slow); after the last, the board turns back to the first one's start, so a
// board that plays the scenario in a loop does not jump.
class SequenceTrajectory final : public Trajectory {
  public:
    static constexpr double kTurn = 3.0;
    explicit SequenceTrajectory(
        std::vector<std::pair<std::string, std::unique_ptr<Trajectory>>> parts) {
        double t = 0.0;
        for (auto& [name, p] : parts) {
            const double d = p->defaultDuration_s();
            parts_.push_back({name, std::move(p), t, d});
            t += d + kTurn;
        }
        duration_s_ = t;
    }
    MotionState at(double t) const override {
        t = std::clamp(t, 0.0, duration_s_);
        for (std::size_t i = 0; i < parts_.size(); ++i) {
            const Part& p = parts_[i];
            if (t > p.start + p.duration + kTurn) continue;
            if (t <= p.start + p.duration) return p.trajectory->at(t - p.start);
            const Quat from = p.trajectory->at(p.duration).attitude;
            const Part& next = parts_[(i + 1) % parts_.size()];
            Quat to = next.trajectory->at(0.0).attitude;
            if (to.dot(from) < 0) to.coeffs() *= -1.0;
            const double t0 = p.start + p.duration;
            auto turn = [&](double u) { return from.slerp(smoothstep((u - t0) / kTurn), to); };
            MotionState m;
            m.attitude = turn(t).normalized();
            m.rate_radps = bodyRateOf(turn, t);
            m.specific_force_mps2 = restForce(t, m.attitude);
            return m;
        }
        return parts_.back().trajectory->at(parts_.back().duration);
    }
    double defaultDuration_s() const override { return duration_s_; }
    std::vector<ScenarioPart> parts() const override {
        std::vector<ScenarioPart> out;
        for (const Part& p : parts_) out.push_back({p.scenario, p.start, p.start + p.duration});
        return out;
    }

  private:
    struct Part {
        std::string scenario;
        std::unique_ptr<Trajectory> trajectory;
        double start, duration;
    };
    std::vector<Part> parts_;
    double duration_s_ = 0.0;
};

// What `imu-workbench --demo` shows, in the calibration wizard's order: a tumble for the
// magnetometer, the still poses for the accelerometer, a still minute for the gyro, then a
// flight.
std::unique_ptr<Trajectory> workbenchDemo(std::mt19937_64& rng) {
    std::vector<std::pair<std::string, std::unique_ptr<Trajectory>>> parts;
    parts.emplace_back("tumble", tumble(rng));
    parts.emplace_back("six-pose", sixPose());
    parts.emplace_back("static", staticBoard(60.0));
    parts.emplace_back("hover", hover(rng));
    return std::make_unique<SequenceTrajectory>(std::move(parts));
}

}  // namespace

std::vector<std::string> scenarioNames() {
    return {"static", "static-long",     "tumble",         "six-pose",     "paper-linear-accel",
            "hover",  "vibrating-hover", "workbench-demo", "thermal-soak", "align-wiggle"};
}

std::unique_ptr<Trajectory> makeTrajectory(const std::string& scenario, unsigned long seed) {
    std::mt19937_64 rng(seed ^ 0x5bd1e995ULL);
    if (scenario == "static") return staticBoard(60.0);
    if (scenario == "static-long") return staticBoard(7200.0);
    // A still board warming from 5 to 55 deg C over 40 min (the temperature: simulator.h).
    if (scenario == "thermal-soak") return staticBoard(2400.0);
    if (scenario == "tumble") return tumble(rng);
    if (scenario == "six-pose") return sixPose();
    if (scenario == "paper-linear-accel") return paperLinearAccel(rng);
    if (scenario == "hover") return hover(rng);
    if (scenario == "vibrating-hover") return vibratingHover(rng);
    if (scenario == "workbench-demo") return workbenchDemo(rng);
    if (scenario == "align-wiggle") return alignWiggle(rng);
    std::string known;
    for (const auto& n : scenarioNames()) known += (known.empty() ? "" : ", ") + n;
    throw std::invalid_argument("unknown scenario '" + scenario + "' (known: " + known + ")");
}

ScenarioPart scenarioPart(const Trajectory& trajectory, const std::string& scenario) {
    for (const ScenarioPart& p : trajectory.parts())
        if (p.scenario == scenario) return p;
    throw std::invalid_argument("the trajectory has no '" + scenario + "' part");
}

}  // namespace imuwb::sim
