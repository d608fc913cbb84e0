// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// "gyro": attitude from the rates alone, initialised once from the accelerometer and
// magnetometer (the heading from the first field reading, when that comes after the start:
// a slow magnetometer's). The drift baseline every other filter is compared with.

#include "imuwb/attitude_filter.h"
#include "imuwb/sample_gate.h"

namespace imuwb {

class GyroIntegrator final : public AttitudeFilter {
  public:
    explicit GyroIntegrator(const SampleGateConfig& gate = {}) : gate_(gate) {}

    std::string name() const override { return "gyro"; }
    bool update(const ImuSample& sample) override;
    Quat attitude() const override { return q_; }
    Vec3 gyroBias_radps() const override { return Vec3::Zero(); }
    bool initialised() const override {
        return initialised_ && (heading_set_ || time_s_ >= kHeadingWait_s);
    }
    const RejectionCounts& rejections() const override { return rejections_; }
    void reset() override;
    std::unique_ptr<AttitudeFilter> clone() const override {
        return std::make_unique<GyroIntegrator>(*this);
    }

  private:
    SampleGate gate_;
    RejectionCounts rejections_;
    bool initialised_ = false;
    bool heading_set_ = false;
    double time_s_ = 0.0;
    Quat q_ = Quat::Identity();
};

}  // namespace imuwb
