// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// The calibration wizard's optional temperature step, without widgets: a still board whose
// temperature changes by 10 K or more (taken cold from a fridge and left to warm on the bench,
// or warming from power-on), and the gyro and accelerometer bias against temperature fitted
// to it (thermal_fit.h, the way PX4's TC_* and ArduPilot's INS_TCAL are made).
//
// While it records, every sample that carries a temperature (imu_sample.h) is kept, and the
// gyro's mean per 0.5 K bin is shown as it grows, so the user sees the bias move with the
// temperature before any fit. A sample without one is counted: a board that sends none cannot
// do this step. finish() fits (thermal_fit.h's refusals become refusal()); the GUI runs it on
// a worker thread. The board must stay in one orientation: the fit takes the still stretches
// and refuses a board that was turned.

#include <optional>
#include <string>
#include <vector>

#include "imuwb/calib/thermal_fit.h"

namespace imuwb::wizard {

class TemperatureStep {
  public:
    // The longest recording (all its samples are kept: 80 bytes each, 1.2 GB for 4 h at 1 kHz).
    static constexpr double kMaxDuration_s = 4.0 * 3600.0;
    static constexpr double kBin_K = 0.5;

    void start();
    // Stops recording; the samples stay for finish().
    void stop();
    void clear();
    // Raw samples; non-finite ones and ones not later than the last taken are skipped.
    void add(const std::vector<ImuSample>& raw);

    bool recording() const { return recording_; }
    double recordedSeconds() const;
    std::size_t samplesWithoutTemperature() const { return without_temperature_; }
    // The temperature range of the samples so far [deg C]; 0 K before two samples.
    double minTemperatureC() const { return min_C_; }
    double maxTemperatureC() const { return max_C_; }
    double spanK() const { return samples_.empty() ? 0.0 : max_C_ - min_C_; }
    // The span against the fit's 10 K, 0..1.
    double progress() const;

    struct Bin {
        double temp_C = 0.0;  // the bin's middle
        Vec3 mean_gyro_radps = Vec3::Zero();
        std::size_t samples = 0;
    };
    // The bins with as many samples as the fit asks of a bin (ThermalFitOptions::
    // min_bin_samples; fewer are noise), by temperature.
    std::vector<Bin> bins() const;

    // Recording stopped with samples, and no fit yet.
    bool readyToFit() const {
        return !recording_ && !samples_.empty() && !fit_ && refusal_.empty();
    }
    // Fits the samples (readyToFit() must hold); touches nothing add() reads while recording()
    // is false.
    void finish();
    const std::optional<calib::ThermalFit>& fit() const { return fit_; }
    const std::string& refusal() const { return refusal_; }
    bool done() const { return fit_.has_value(); }
    const std::vector<ImuSample>& samples() const { return samples_; }
    std::vector<std::string> hints() const;

  private:
    struct Sum {
        Vec3 gyro = Vec3::Zero();
        std::size_t n = 0;
    };
    std::vector<ImuSample> samples_;
    std::vector<std::pair<long, Sum>> bins_;  // by bin index floor(T / kBin_K), sorted
    bool recording_ = false;
    std::size_t without_temperature_ = 0;
    double min_C_ = 0.0, max_C_ = 0.0;
    std::optional<calib::ThermalFit> fit_;
    std::string refusal_;
};

}  // namespace imuwb::wizard
