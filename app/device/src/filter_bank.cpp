// SPDX-License-Identifier: GPL-3.0-or-later
#include "imuwb/device/filter_bank.h"

#include <stdexcept>

#include "imuwb/filter_factory.h"

namespace imuwb::device {

void LiveBatch::clear() {
    raw.clear();
    samples.clear();
    estimates.clear();
    comparison.clear();
    references.clear();
    learned = {};
}

void LiveBatch::append(const LiveBatch& from, std::size_t first, std::size_t last) {
    auto take = [&](auto& to, const auto& src) {
        if (src.size() >= last) to.insert(to.end(), src.begin() + first, src.begin() + last);
    };
    take(raw, from.raw);
    take(samples, from.samples);
    take(estimates, from.estimates);
    take(comparison, from.comparison);
    take(references, from.references);
    if (last == from.size() && last > first) learned = from.learned;
}

FilterBank::FilterBank() { filters_[kMain] = makeFilter("robust"); }

FilterBank::FilterBank(const FilterBank& other)
    : profile_(other.profile_), corrector_(other.corrector_) {
    for (int i = 0; i < 2; ++i)
        if (other.filters_[i]) filters_[i] = other.filters_[i]->clone();
}

FilterBank& FilterBank::operator=(const FilterBank& other) {
    if (this != &other) *this = FilterBank(other);
    return *this;
}

void FilterBank::setFilter(int slot, const std::string& name) {
    if (slot != kMain && slot != kComparison) throw std::invalid_argument("no filter slot");
    if (name.empty()) {
        if (slot == kMain) throw std::invalid_argument("the main filter cannot be switched off");
        filters_[slot].reset();
        return;
    }
    filters_[slot] = makeFilter(name);
}

std::string FilterBank::filterName(int slot) const {
    return filters_[slot] ? filters_[slot]->name() : std::string();
}

std::optional<AttitudeEkfConfig> FilterBank::config(int slot) const {
    const auto* ekf = dynamic_cast<const AttitudeEkf*>(filters_[slot].get());
    if (!ekf) return std::nullopt;
    return ekf->config();
}

void FilterBank::setConfig(int slot, const AttitudeEkfConfig& config) {
    auto* ekf = dynamic_cast<AttitudeEkf*>(filters_[slot].get());
    if (!ekf) throw std::logic_error("filter slot " + std::to_string(slot) + " holds no EKF");
    ekf->setConfig(config);
}

void FilterBank::setCalibration(std::optional<calib::CalibrationProfile> profile) {
    corrector_.reset();
    profile_ = profile;
    if (profile) corrector_.emplace(*profile);
    reset();
}

void FilterBank::reset() {
    for (auto& f : filters_)
        if (f) f->reset();
}

void FilterBank::process(const ImuSample& raw, const std::optional<Quat>& reference,
                         LiveBatch& out) {
    const ImuSample c = corrector_ ? (*corrector_)(raw) : raw;
    filters_[kMain]->update(c);
    out.raw.push_back(raw);
    out.samples.push_back(c);
    out.estimates.push_back(filters_[kMain]->attitude());
    if (filters_[kComparison]) {
        filters_[kComparison]->update(c);
        out.comparison.push_back(filters_[kComparison]->attitude());
    }
    out.references.push_back(reference);
}

void FilterBank::noteLearned(LiveBatch& out) const {
    if (out.size() > 0) out.learned = {learned(kMain), learned(kComparison)};
}

std::optional<LearnedState> FilterBank::learned(int slot) const {
    const AttitudeFilter* f = filters_[slot].get();
    if (!f) return std::nullopt;
    LearnedState s;
    // The gyro integrator's bias is zero because it has none, not because it learned so.
    if (dynamic_cast<const AttitudeEkf*>(f)) s.gyro_bias_radps = f->gyroBias_radps();
    s.mag_delay_s = f->magnetometerDelay_s();
    s.gyro_scale = f->gyroScaleCorrection();
    return s;
}

}  // namespace imuwb::device
