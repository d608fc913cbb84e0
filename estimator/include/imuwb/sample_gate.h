// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Per-sample input validation shared by every filter: nothing invalid reaches a state.

#include "imuwb/attitude_filter.h"

namespace imuwb {

struct SampleGateConfig {
    double max_dt_s = 0.5;           // a longer gap restarts the time base (sample dropped)
    double min_vector_norm = 1e-6;   // |acc| [m/s^2] or |mag| [uT] below this counts as zero
    double gyro_range_radps = 34.9;  // full scale, 2000 deg/s; <= 0 disables the check
    double acc_range_mps2 = 156.9;   // full scale, 16 g; <= 0 disables the check
    // Readings beyond these cannot come from a working sensor (garbage on the line): the
    // session model's ranges (imu_sample.h), one definition for files, decoders and filters.
    double gyro_limit_radps = kMaxAbsGyro_radps;
    double acc_limit_mps2 = kMaxAbsAcc_mps2;
    double mag_limit_uT = kMaxAbsMag_uT;
    // A magnetometer slower than the IMU may repeat its last reading on the samples between its
    // own (BROAD's repeats 29 % of them): a reading bit-identical to the last one after the
    // board turned the field by more than this [rad] is that held value, not a new measurement
    // (a real field reading differs by then: 0.5 deg of 50 uT is 0.4 uT, more than any
    // magnetometer's resolution). The turn is the integrated rate's part across the field,
    // |(sum omega dt) x m| / |m|: a turn about the field's own axis, or back to where the
    // reading was, leaves a real reading as it was. While the board is still a repeat is a
    // reading like any other. 0 = off.
    double held_mag_turn_rad = 0.0087;
};

// What the gate decided about one sample.
struct GatedSample {
    bool accepted = false;
    bool first = false;  // first accepted sample (dt_s is 0)
    // The first accepted sample after a forward gap longer than max_dt (its dt_s is the step
    // since the sample that restarted the time base): what the state held is stale.
    bool after_gap = false;
    double dt_s = 0.0;
    bool acc_usable = false;  // non-zero, not saturated
    bool acc_saturated = false;
    bool mag_usable = false;  // non-zero and not a held value
    bool gyro_saturated = false;
};

class SampleGate {
  public:
    explicit SampleGate(const SampleGateConfig& config = {}) : config_(config) {}

    GatedSample check(const ImuSample& sample, RejectionCounts& counts);
    void reset() {
        have_previous_ = false;
        gap_pending_ = false;
        last_mag_uT_.setZero();
        turn_since_mag_change_rad_.setZero();
    }
    const SampleGateConfig& config() const { return config_; }

  private:
    SampleGateConfig config_;
    bool have_previous_ = false;
    double previous_t_s_ = 0.0;
    bool gap_pending_ = false;  // a gap restarted the time base: the next accepted sample says so
    Vec3 last_mag_uT_ = Vec3::Zero();                // the last non-zero magnetometer reading
    Vec3 turn_since_mag_change_rad_ = Vec3::Zero();  // sum of omega dt since it changed
};

}  // namespace imuwb
