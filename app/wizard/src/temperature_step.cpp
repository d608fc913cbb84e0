// SPDX-License-Identifier: GPL-3.0-or-later
#include "imuwb/wizard/temperature_step.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace imuwb::wizard {

void TemperatureStep::start() {
    clear();
    recording_ = true;
}

void TemperatureStep::stop() { recording_ = false; }

void TemperatureStep::clear() {
    samples_.clear();
    bins_.clear();
    recording_ = false;
    without_temperature_ = 0;
    min_C_ = max_C_ = 0.0;
    fit_.reset();
    refusal_.clear();
}

double TemperatureStep::recordedSeconds() const {
    return samples_.size() < 2 ? 0.0 : samples_.back().t_s - samples_.front().t_s;
}

double TemperatureStep::progress() const {
    if (fit_) return 1.0;
    return std::min(1.0, spanK() / calib::ThermalFitOptions{}.min_span_K);
}

void TemperatureStep::add(const std::vector<ImuSample>& raw) {
    if (!recording_) return;
    for (const ImuSample& s : raw) {
        if (!s.gyro_radps.allFinite() || !s.acc_mps2.allFinite()) continue;
        if (!samples_.empty() && !(s.t_s > samples_.back().t_s)) continue;  // replayed again
        if (!s.hasTemperature()) {
            ++without_temperature_;
            continue;
        }
        if (samples_.empty()) min_C_ = max_C_ = s.temp_C;
        min_C_ = std::min(min_C_, s.temp_C);
        max_C_ = std::max(max_C_, s.temp_C);
        samples_.push_back(s);
        const long index = static_cast<long>(std::floor(s.temp_C / kBin_K));
        auto at = std::lower_bound(bins_.begin(), bins_.end(), index,
                                   [](const auto& bin, long i) { return bin.first < i; });
        if (at == bins_.end() || at->first != index) at = bins_.insert(at, {index, Sum{}});
        at->second.gyro += s.gyro_radps;
        ++at->second.n;
        if (recordedSeconds() >= kMaxDuration_s) {
            recording_ = false;
            return;
        }
    }
}

std::vector<TemperatureStep::Bin> TemperatureStep::bins() const {
    std::vector<Bin> out;
    out.reserve(bins_.size());
    const std::size_t enough = calib::ThermalFitOptions{}.min_bin_samples;
    for (const auto& [index, sum] : bins_) {
        if (sum.n < enough) continue;
        Bin b;
        b.temp_C = (static_cast<double>(index) + 0.5) * kBin_K;
        b.mean_gyro_radps = sum.gyro / static_cast<double>(sum.n);
        b.samples = sum.n;
        out.push_back(b);
    }
    return out;
}

void TemperatureStep::finish() {
    if (!readyToFit()) return;
    try {
        fit_ = calib::fitThermal(samples_);
    } catch (const calib::CalibrationRefused& e) {
        refusal_ = e.what();
    }
}

std::vector<std::string> TemperatureStep::hints() const {
    std::vector<std::string> out;
    char text[200];
    if (fit_) {
        const calib::ThermalCalibration& t = fit_->calibration;
        std::snprintf(text, sizeof text,
                      "fitted over %.1f to %.1f deg C: gyro orders %d/%d/%d, accelerometer "
                      "orders %d/%d/%d (by AIC)",
                      t.min_C, t.max_C, t.gyro_radps[0].order, t.gyro_radps[1].order,
                      t.gyro_radps[2].order, t.accel_mps2[0].order, t.accel_mps2[1].order,
                      t.accel_mps2[2].order);
        out.push_back(text);
        out.push_back(
            "outside that range the profile holds the bias at the nearest end (clamped, as "
            "PX4 and ArduPilot do)");
        return out;
    }
    if (!refusal_.empty()) out.push_back("fit: " + refusal_);
    if (without_temperature_ > 0 && samples_.empty()) {
        out.push_back(
            "the board sends no temperature: this step needs a format that carries it (the "
            "native temperature frame, MAVLink IMU messages, a temp_C column)");
        return out;
    }
    if (!recording_ && samples_.empty()) {
        out.push_back(
            "optional: skip it unless the board's bias drifts with temperature. Chill the board "
            "(a fridge, in a bag against condensation), power it, lay it still in one "
            "orientation, press Start and let it warm; 10 K or more, 30 K for a good curve");
        return out;
    }
    if (spanK() < calib::ThermalFitOptions{}.min_span_K) {
        std::snprintf(text, sizeof text,
                      "%.1f K so far of the 10 K the fit needs: keep the board still while it "
                      "warms or cools",
                      spanK());
        out.push_back(text);
    } else if (recording_) {
        out.push_back("enough range for a fit: stop when the temperature has settled");
    }
    return out;
}

}  // namespace imuwb::wizard
