// SPDX-License-Identifier: GPL-3.0-or-later
#include "imuwb/protocol/decoder.h"

#include <algorithm>
#include <array>
#include <cmath>

namespace imuwb::protocol {

std::uint64_t Decoder::sequenceGap(std::uint32_t sequence, int bits, std::uint32_t source) {
    const std::uint64_t modulus = std::uint64_t{1} << bits;
    std::uint64_t gap = 0;
    if (const auto it = last_sequence_.find(source); it != last_sequence_.end()) {
        const std::uint64_t step = (sequence + modulus - it->second) % modulus;
        // A step of more than half the range is a restart or reordering, not a gap.
        if (step > 1 && step < modulus / 2) gap = step - 1;
    }
    last_sequence_[source] = sequence;
    return gap;
}

void Decoder::countSequence(std::uint32_t sequence, int bits, std::uint32_t source) {
    stats_.samples_lost += sequenceGap(sequence, bits, source);
}

void Decoder::countByClock(double t_s) {
    constexpr std::size_t kSteps = 32, kMinSteps = 3;
    constexpr double kRestart_s = 60.0;
    if (!std::isfinite(t_s)) return;
    const std::optional<double> last = last_clock_s_;
    last_clock_s_ = t_s;
    if (!last) return;
    const double step = t_s - *last;
    if (!(step > 0.0) || step > kRestart_s) return;
    if (recent_steps_s_.size() >= kMinSteps) {
        // On the stack: this runs for every sample.
        std::array<double, kSteps> sorted;
        const auto end = std::copy(recent_steps_s_.begin(), recent_steps_s_.end(), sorted.begin());
        const auto middle = sorted.begin() + (end - sorted.begin()) / 2;
        std::nth_element(sorted.begin(), middle, end);
        const double period = *middle;
        const double periods = std::round(step / period);
        if (period > 0.0 && step > 1.5 * period) {
            stats_.samples_lost += static_cast<std::uint64_t>(periods) - 1;
            return;  // a gap is not a step of the nominal rate
        }
    }
    if (recent_steps_s_.size() < kSteps) {
        recent_steps_s_.push_back(step);
    } else {
        recent_steps_s_[next_step_] = step;
        next_step_ = (next_step_ + 1) % kSteps;
    }
}

namespace {

// Channel by channel: acc [m/s^2], gyro [rad/s], mag [uT].
Eigen::Matrix<double, 9, 1> channels(const ImuSample& s) {
    Eigen::Matrix<double, 9, 1> c;
    c << s.acc_mps2, s.gyro_radps, s.mag_uT;
    return c;
}

}  // namespace

bool Decoder::acceptReadings(const ImuSample& sample) {
    if (readingsWithinSensorRanges(sample)) return true;
    --stats_.frames_accepted;
    ++stats_.frames_bad_length;
    return false;
}

void Decoder::flagImplausible(const ImuSample& sample) {
    static const Eigen::Matrix<double, 9, 1> kSpike =
        (Eigen::Matrix<double, 9, 1>() << Eigen::Vector3d::Constant(kStandardGravity_mps2),
         Eigen::Vector3d::Constant(1.0), Eigen::Vector3d::Constant(20.0))
            .finished();
    static const Eigen::Matrix<double, 9, 1> kRange =
        (Eigen::Matrix<double, 9, 1>() << Eigen::Vector3d::Constant(50.0 * kStandardGravity_mps2),
         Eigen::Vector3d::Constant(50.0), Eigen::Vector3d::Constant(5000.0))
            .finished();
    const Eigen::Matrix<double, 9, 1> now = channels(sample);
    if ((now.cwiseAbs().array() > kRange.array()).any()) {
        ++stats_.samples_flagged;
        return;  // not a neighbour for the next check either
    }
    if (last_two_.size() == 2) {
        const auto before = channels(last_two_[0]), middle = channels(last_two_[1]);
        const auto off_before = (middle - before).cwiseAbs().array();
        const auto off_after = (middle - now).cwiseAbs().array();
        const auto neighbours = (now - before).cwiseAbs().array();
        if ((off_before > kSpike.array() && off_after > kSpike.array() &&
             neighbours < 0.5 * kSpike.array())
                .any())
            ++stats_.samples_flagged;
        last_two_.erase(last_two_.begin());
    }
    last_two_.push_back(sample);
}

}  // namespace imuwb::protocol
