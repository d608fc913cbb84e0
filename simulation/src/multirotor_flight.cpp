// SPDX-License-Identifier: GPL-3.0-or-later
#include "multirotor_flight.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <vector>

namespace imuwb::sim {

namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kG = kStandardGravity_mps2;

// The flight's timeline [s]: still on the ground, take-off, hover, manoeuvres, hover, landing,
// still again.
constexpr double kSpinUp_s = 3.0;
constexpr double kTakeOff_s = 4.0, kTakeOffLength_s = 4.0, kClimb_m = 5.0;
constexpr double kManoeuvresFrom_s = 14.0, kManoeuvresTo_s = 74.0;
constexpr double kLanding_s = 80.0, kLandingLength_s = 5.0;
constexpr double kSpinDown_s = 86.0, kDuration_s = 90.0;

// Linear rotor drag: the rotors' induced drag is about proportional to the airspeed in the
// rotor plane (Leishman, Principles of Helicopter Aerodynamics; the "rotor drag" effect that
// makes a multirotor's accelerometer read -k v horizontally). Typical small quadrotors
// 0.2-0.5 1/s.
constexpr double kRotorDrag_per_s = 0.3;

// A smooth pulse 0 -> 1 -> 0 over [0, 1] with zero first and second derivatives at the ends:
// sin^4(pi x), and its derivative with respect to x.
double pulse(double x) {
    if (x <= 0.0 || x >= 1.0) return 0.0;
    const double s = std::sin(kPi * x);
    return s * s * s * s;
}
double pulseRate(double x) {
    if (x <= 0.0 || x >= 1.0) return 0.0;
    const double s = std::sin(kPi * x);
    return 4.0 * kPi * s * s * s * std::cos(kPi * x);
}
// A smooth step 0 -> 1 over [0, 1] (the integral of the pulse, normalised: its mean is 3/8).
double step(double x) {
    x = std::clamp(x, 0.0, 1.0);
    // Integral of sin^4(pi u) du from 0 to x, divided by 3/8.
    const double integral = 3.0 * x / 8.0 - std::sin(2.0 * kPi * x) / (4.0 * kPi) +
                            std::sin(4.0 * kPi * x) / (32.0 * kPi);
    return integral / 0.375;
}

// One velocity leg: v(t) = peak * direction * pulse((t - start) / length).
struct Leg {
    double start_s, length_s;
    Vec3 peak_velocity_mps;  // NED
};

// One motor's vibration at the IMU: its rotation frequency (modulated as the controller
// changes its speed), and the blade-pass harmonic at twice it, each along a fixed direction.
struct Motor {
    double frequency_hz, modulation, modulation_hz, phase;
    Vec3 fundamental_mps2, blade_pass_mps2;  // amplitudes at hover thrust, body axes
    Vec3 angular_radps;                      // the frame's angular vibration, body axes
};

// The frame's resonance bursts (a loose propeller, a hard manoeuvre): the vibration grows
// far past the accelerometer's 16 g range for about a second.
struct Burst {
    double start_s, length_s, gain;
};

class VibratingHover final : public Trajectory {
  public:
    explicit VibratingHover(std::mt19937_64& rng) {
        std::uniform_real_distribution<double> u(0.0, 1.0);
        yaw0_ = 2.0 * kPi * u(rng);
        // Manoeuvres: overlapping legs in random horizontal directions, 3-12 m/s peak over
        // 5-9 s (peak accelerations of 2-5 m/s^2, held for seconds: 10-30 deg of tilt).
        for (double t = kManoeuvresFrom_s; t < kManoeuvresTo_s - 5.0;) {
            const double length = 5.0 + 4.0 * u(rng);
            const double speed = 3.0 + 9.0 * u(rng);
            const double heading = 2.0 * kPi * u(rng);
            const double climb = (u(rng) - 0.5) * 2.0;
            legs_.push_back(
                {t, length, Vec3(speed * std::cos(heading), speed * std::sin(heading), climb)});
            t += length * (0.45 + 0.4 * u(rng));
        }
        // Yaw turns of 30-120 deg over 3-6 s.
        for (double t = kManoeuvresFrom_s; t < kManoeuvresTo_s;) {
            turns_.push_back({t, 3.0 + 3.0 * u(rng), (u(rng) < 0.5 ? -1.0 : 1.0) *
                                                         (30.0 + 90.0 * u(rng)) * kPi / 180.0});
            t += 8.0 + 8.0 * u(rng);
        }
        // Four motors turning at 85-125 Hz at hover, up to +-15 % with the controller.
        auto direction = [&](double low, double high) {
            Vec3 v;
            for (int i = 0; i < 3; ++i)
                v(i) = (u(rng) < 0.5 ? -1.0 : 1.0) * (low + (high - low) * u(rng));
            return v;
        };
        for (Motor& m : motors_) {
            m.frequency_hz = 85.0 + 40.0 * u(rng);
            m.modulation = 0.05 + 0.10 * u(rng);
            m.modulation_hz = 0.1 + 0.4 * u(rng);
            m.phase = 2.0 * kPi * u(rng);
            m.fundamental_mps2 = direction(0.8, 2.2).cwiseProduct(Vec3(1.0, 1.0, 1.5));
            m.blade_pass_mps2 = 0.6 * direction(0.8, 2.2);
            m.angular_radps = direction(0.02, 0.06);
        }
        for (int i = 0; i < 3; ++i) {
            const double start = kManoeuvresFrom_s + (kManoeuvresTo_s - kManoeuvresFrom_s) *
                                                         (i + 0.2 + 0.6 * u(rng)) / 3.0;
            bursts_.push_back({start, 0.6 + 0.6 * u(rng), 30.0 + 15.0 * u(rng)});
        }
    }

    MotionState at(double t) const override {
        MotionState m;
        m.attitude = attitude(t);
        m.rate_radps = bodyRateOf([this](double s) { return attitude(s); }, t);
        // Thrust and drag together give the specific force a - g; the vibration rides on it.
        const Vec3 f_ned = acceleration(t) - gravityNed_mps2();
        m.specific_force_mps2 = m.attitude.conjugate() * f_ned + linearVibration(t);
        return m;
    }
    double defaultDuration_s() const override { return kDuration_s; }

  private:
    Vec3 velocity(double t) const {
        Vec3 v(0.0, 0.0, 0.0);
        for (const Leg& l : legs_) v += l.peak_velocity_mps * pulse((t - l.start_s) / l.length_s);
        // Take-off climbs and landing descends kClimb_m (pulse's mean is 3/8).
        const double vz = kClimb_m / (0.375 * kTakeOffLength_s);
        v.z() += -vz * pulse((t - kTakeOff_s) / kTakeOffLength_s) +
                 vz * (kTakeOffLength_s / kLandingLength_s) *
                     pulse((t - kLanding_s) / kLandingLength_s);
        return v;
    }
    Vec3 acceleration(double t) const {
        Vec3 a(0.0, 0.0, 0.0);
        for (const Leg& l : legs_)
            a += l.peak_velocity_mps * pulseRate((t - l.start_s) / l.length_s) / l.length_s;
        const double vz = kClimb_m / (0.375 * kTakeOffLength_s);
        a.z() += -vz * pulseRate((t - kTakeOff_s) / kTakeOffLength_s) / kTakeOffLength_s +
                 vz * (kTakeOffLength_s / kLandingLength_s) *
                     pulseRate((t - kLanding_s) / kLandingLength_s) / kLandingLength_s;
        return a;
    }
    bool airborne(double t) const {
        return t > kTakeOff_s && t < kLanding_s + kLandingLength_s;
    }
    // Thrust per mass [m/s^2], NED: m a = m g + T - m k v (drag only in the air).
    Vec3 thrust(double t) const {
        const Vec3 drag = airborne(t) ? Vec3(-kRotorDrag_per_s * velocity(t)) : Vec3::Zero();
        return acceleration(t) - gravityNed_mps2() - drag;
    }
    double yaw(double t) const {
        double psi = yaw0_;
        for (const auto& [start, length, angle] : turns_) psi += angle * step((t - start) / length);
        return psi;
    }
    // The body's -Z axis along the thrust, X as close to the yaw heading as that allows
    // (the attitude a multirotor must take to produce that acceleration).
    Quat flightAttitude(double t) const {
        const Vec3 z_body = -thrust(t).normalized();
        const double psi = yaw(t);
        const Vec3 heading(std::cos(psi), std::sin(psi), 0.0);
        const Vec3 y_body = z_body.cross(heading).normalized();
        const Vec3 x_body = y_body.cross(z_body);
        Eigen::Matrix3d r;
        r.col(0) = x_body;
        r.col(1) = y_body;
        r.col(2) = z_body;
        return Quat(r);
    }
    // How hard the motors work: 0 on the ground, thrust / g in the air (1 at hover), ramping
    // up and down with the motors.
    double throttle(double t) const {
        const double on =
            std::clamp((t - kSpinUp_s) / 1.0, 0.0, 1.0) * std::clamp(kSpinDown_s - t, 0.0, 1.0);
        return on * std::max(0.3, thrust(t).norm() / kG);
    }
    double burstGain(double t) const {
        double g = 1.0;
        for (const Burst& b : bursts_) g += (b.gain - 1.0) * pulse((t - b.start_s) / b.length_s);
        return g;
    }
    // Motor phase: the integral of 2 pi f (1 + m sin(2 pi f_m t)), in closed form.
    static double motorPhase(const Motor& m, double t) {
        return 2.0 * kPi * m.frequency_hz *
                   (t - m.modulation * std::cos(2.0 * kPi * m.modulation_hz * t) /
                            (2.0 * kPi * m.modulation_hz)) +
               m.phase;
    }
    Vec3 linearVibration(double t) const {
        const double level = throttle(t);
        if (level <= 0.0) return Vec3::Zero();
        Vec3 v = Vec3::Zero();
        for (const Motor& m : motors_) {
            const double phase = motorPhase(m, t);
            v += m.fundamental_mps2 * std::sin(phase) + m.blade_pass_mps2 * std::sin(2.0 * phase);
        }
        return level * level * burstGain(t) * v;
    }
    // The frame's angular vibration as a small rotation [rad]: the integral of
    // w sin(phase), -w cos(phase) / (2 pi f).
    Vec3 angularVibration(double t) const {
        const double level = throttle(t);
        if (level <= 0.0) return Vec3::Zero();
        Vec3 angle = Vec3::Zero();
        for (const Motor& m : motors_)
            angle -= m.angular_radps * std::cos(motorPhase(m, t)) / (2.0 * kPi * m.frequency_hz);
        return level * level * angle;
    }
    Quat attitude(double t) const {
        // On the ground the "thrust" is the ground's reaction: level, at the start's yaw.
        const Quat flight = flightAttitude(t);
        const Vec3 jitter = angularVibration(t);
        const double angle = jitter.norm();
        if (angle == 0.0) return flight;
        return flight * Quat(Eigen::AngleAxisd(angle, jitter / angle));
    }

    double yaw0_ = 0.0;
    std::vector<Leg> legs_;
    std::vector<std::array<double, 3>> turns_;  // start [s], length [s], angle [rad]
    std::array<Motor, 4> motors_{};
    std::vector<Burst> bursts_;
};

}  // namespace

std::unique_ptr<Trajectory> vibratingHover(std::mt19937_64& rng) {
    return std::make_unique<VibratingHover>(rng);
}

}  // namespace imuwb::sim
