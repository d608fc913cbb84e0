// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// The interface every attitude estimator implements. Frames: see frames.h.

#include <cstddef>
#include <memory>
#include <optional>
#include <string>

#include "imuwb/imu_sample.h"

namespace imuwb {

// Why samples or single measurements never reached a filter's state.
struct RejectionCounts {
    std::size_t non_finite = 0;          // NaN or Inf anywhere in the sample: whole sample dropped
    std::size_t implausible = 0;         // far beyond any sensor's range: whole sample dropped
    std::size_t bad_time_step = 0;       // dt <= 0 or dt > max_dt: whole sample dropped
    std::size_t restarts_after_gap = 0;  // attitude taken again from acc/mag after such a gap
    std::size_t zero_acc = 0;            // |acc| ~ 0: accelerometer correction skipped
    std::size_t zero_mag = 0;            // |mag| ~ 0: magnetometer correction skipped
    std::size_t held_mag = 0;            // the last reading repeated (sample_gate.h): no new one
    std::size_t saturated_gyro = 0;      // a gyro axis at its range
    std::size_t saturated_acc = 0;       // an accelerometer axis at its range: correction skipped
    std::size_t mag_disturbed = 0;       // magnetometer gated as disturbed (robust filter)
    std::size_t numeric_faults = 0;      // an update produced a non-finite state: undone

    // Samples dropped before reaching the state.
    std::size_t samplesRejected() const { return non_finite + implausible + bad_time_step; }
};

// A filter that starts before its first magnetometer reading (a slow magnetometer's) waits this
// long for one before it reports an attitude whose heading is arbitrary (a 6D session) [s].
inline constexpr double kHeadingWait_s = 1.0;

class AttitudeFilter {
  public:
    virtual ~AttitudeFilter() = default;

    // The registered name ("paper", "robust", ...).
    virtual std::string name() const = 0;
    // Feeds one sample. Returns false when the sample was rejected as a whole.
    virtual bool update(const ImuSample& sample) = 0;
    // Current body-to-NED attitude; identity until the first accepted sample.
    virtual Quat attitude() const = 0;
    // Current gyro bias estimate [rad/s] (zero for filters that do not estimate it).
    virtual Vec3 gyroBias_radps() const = 0;
    // Whether attitude() is an estimate yet (see kHeadingWait_s).
    virtual bool initialised() const = 0;
    virtual const RejectionCounts& rejections() const = 0;
    // The magnetometer's delay behind the gyro [s] the filter turns its readings by (estimated
    // or given, attitude_ekf.h); nullopt for a filter that does not.
    virtual std::optional<double> magnetometerDelay_s() const { return std::nullopt; }
    // The gyro's scale correction s per axis [-] the filter applies, the true rate being
    // (1 + s) times the reading (attitude_ekf.h, GyroScale); nullopt for a filter that does not
    // estimate it.
    virtual std::optional<Vec3> gyroScaleCorrection() const { return std::nullopt; }
    // Forgets all state; the next sample initialises again.
    virtual void reset() = 0;
    // A copy with the same configuration and state, which goes on as this one would (so a
    // replay can run a filter forward on another thread).
    virtual std::unique_ptr<AttitudeFilter> clone() const = 0;
};

}  // namespace imuwb
