// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// What runs on every sample of a stream, live or replayed: the calibration profile (when one
// is applied), then the main filter and, optionally, a second one on the same samples (the
// paper's experiment 2: two configurations compared on one flight). Parameters can be changed
// while running: the filter keeps its state and uses the new ones from the next sample on.

#include <QMetaType>
#include <array>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "imuwb/attitude_ekf.h"
#include "imuwb/calib/calibration_profile.h"

namespace imuwb::device {

// What a filter has learned of the board by a sample (attitude_filter.h); each part is nullopt
// for a filter that does not estimate it (the gyro integrator: all three).
struct LearnedState {
    std::optional<Vec3> gyro_bias_radps;  // subtracted from the reading
    std::optional<double> mag_delay_s;    // the magnetometer behind the gyro, estimated or given
    std::optional<Vec3> gyro_scale;       // s per axis: the true rate is (1 + s) times the reading
};

// What a run of samples produced; every vector has one entry per sample, except `comparison`,
// which is empty when no second filter runs.
struct LiveBatch {
    std::vector<ImuSample> raw;                   // as decoded
    std::vector<ImuSample> samples;               // calibrated: what the filters saw
    std::vector<Quat> estimates;                  // the main filter's attitude after each
    std::vector<Quat> comparison;                 // the second filter's
    std::vector<std::optional<Quat>> references;  // the reference attitude, when there is one
    // The main (kMain) and the second filter's learned state after the last sample; nullopt
    // for an empty batch or an empty slot.
    std::array<std::optional<LearnedState>, 2> learned;

    std::size_t size() const { return samples.size(); }
    void clear();
    // Appends entries [first, last) of `from`; the learned state too when `last` is its end.
    void append(const LiveBatch& from, std::size_t first, std::size_t last);
};

class FilterBank {
  public:
    static constexpr int kMain = 0, kComparison = 1;
    FilterBank();
    // Copies carry the filters' state (AttitudeFilter::clone): a copy goes on as the
    // original would.
    FilterBank(const FilterBank& other);
    FilterBank& operator=(const FilterBank& other);
    FilterBank(FilterBank&&) = default;
    FilterBank& operator=(FilterBank&&) = default;
    // Throws std::invalid_argument for an unknown name; "" switches the comparison off (the
    // main filter cannot be off). The new filter starts afresh.
    void setFilter(int slot, const std::string& name);
    // "" when the slot is off.
    std::string filterName(int slot) const;
    // The EKF configuration of the slot; nullopt for the gyro integrator or an empty slot.
    std::optional<AttitudeEkfConfig> config(int slot) const;
    // Throws std::logic_error when the slot holds no EKF.
    void setConfig(int slot, const AttitudeEkfConfig& config);
    void setCalibration(std::optional<calib::CalibrationProfile> profile);
    bool calibrated() const { return corrector_.has_value(); }
    const std::optional<calib::CalibrationProfile>& calibration() const { return profile_; }
    // Every filter starts afresh.
    void reset();
    void process(const ImuSample& raw, const std::optional<Quat>& reference, LiveBatch& out);
    // After the batch's last process(): its learned state (LiveBatch::learned), once per batch
    // rather than on every sample.
    void noteLearned(LiveBatch& out) const;
    // What the slot's filter has learned so far; nullopt for an empty slot.
    std::optional<LearnedState> learned(int slot) const;

  private:
    std::unique_ptr<AttitudeFilter> filters_[2];
    std::optional<calib::CalibrationProfile> profile_;
    std::optional<calib::Corrector> corrector_;
};

}  // namespace imuwb::device

Q_DECLARE_METATYPE(imuwb::device::LiveBatch)
