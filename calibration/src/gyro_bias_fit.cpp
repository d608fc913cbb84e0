// SPDX-License-Identifier: GPL-3.0-or-later
#include "imuwb/calib/gyro_bias_fit.h"

#include <cmath>

namespace imuwb::calib {

GyroBiasFit fitGyroBias(const std::vector<ImuSample>& samples,
                        const std::vector<StillInterval>& still, double min_noise_seconds) {
    if (still.empty())
        throw CalibrationRefused(
            "no still interval of 2 s or more (a stretch in which the magnetometer's field "
            "turns is no rest, however steady the gyro): leave the board untouched on the "
            "bench");
    GyroBiasFit out;
    Vec3 sum = Vec3::Zero(), sum2 = Vec3::Zero();
    const StillInterval* longest = &still.front();
    for (const StillInterval& iv : still) {
        for (std::size_t i = iv.first; i <= iv.last; ++i) {
            sum += samples[i].gyro_radps;
            sum2 += samples[i].gyro_radps.cwiseAbs2();
        }
        out.still_samples += iv.last - iv.first + 1;
        out.still_seconds += iv.t_end_s - iv.t_begin_s;
        if (iv.t_end_s - iv.t_begin_s > longest->t_end_s - longest->t_begin_s) longest = &iv;
    }
    const double n = static_cast<double>(out.still_samples);
    const Vec3 mean = sum / n;
    const Vec3 variance = (sum2 / n - mean.cwiseAbs2()).cwiseMax(0.0);
    out.calibration.bias_radps = mean;
    // White-noise standard error of the mean; the Gauss-Markov drift during the recording is
    // not in it (the noise model says how fast the bias wanders).
    out.calibration.bias_sigma_radps = (variance / n).cwiseSqrt();
    if (longest->t_end_s - longest->t_begin_s >= min_noise_seconds) {
        const double dt = (longest->t_end_s - longest->t_begin_s) /
                          static_cast<double>(longest->last - longest->first);
        std::array<GyroNoiseModel, 3> models;
        std::array<BiasAutocorrelationFit, 3> checks;
        std::array<GaussMarkovLikelihoodFit, 3> likelihood;
        bool checked = true, likelihood_ran = true;
        for (int axis = 0; axis < 3; ++axis) {
            std::vector<double> x;
            x.reserve(longest->last - longest->first + 1);
            for (std::size_t i = longest->first; i <= longest->last; ++i)
                x.push_back(samples[i].gyro_radps(axis));
            models[axis] = fitGyroNoise(overlappingAllanDeviation(x, dt));
            double beta = models[axis].gm_beta_per_s;
            try {
                likelihood[axis] = fitGaussMarkovLikelihood(x, dt);
                beta = likelihood[axis].beta_per_s;
            } catch (const CalibrationRefused&) {
                likelihood_ran = false;  // too few blocks: the Allan fit's Gauss-Markov stands
            }
            try {
                checks[axis] = fitBiasAutocorrelation(x, dt, beta);
            } catch (const CalibrationRefused&) {
                checked = false;  // a record too short for it: no cross-check
            }
        }
        out.noise = models;
        if (likelihood_ran) out.gauss_markov = likelihood;
        if (checked) out.beta_cross_check = checks;
    }
    return out;
}

std::optional<GyroNoiseCalibration> GyroBiasFit::noiseCalibration() const {
    if (!noise) return std::nullopt;
    GyroNoiseCalibration c;
    for (int i = 0; i < 3; ++i) {
        const GyroNoiseModel& m = (*noise)[static_cast<std::size_t>(i)];
        c.white_noise_radps_sqrthz(i) = m.white_noise_radps_sqrthz;
        c.white_noise_sigma(i) = m.white_noise_sigma;
        c.bias_instability_radps(i) = m.bias_instability_radps;
        c.bias_instability_sigma(i) = m.bias_instability_sigma;
        c.rate_random_walk_radps_sqrts(i) = m.rate_random_walk_radps_sqrts;
        c.rate_random_walk_sigma(i) = m.rate_random_walk_sigma;
        c.gm_sigma_radps(i) = m.gm_sigma_radps;
        c.gm_sigma_sigma(i) = m.gm_sigma_sigma;
        c.gm_beta_per_s(i) = m.gm_beta_per_s;
        c.gm_beta_sigma(i) = m.gm_beta_sigma;
        if (gauss_markov) {
            const GaussMarkovLikelihoodFit& l = (*gauss_markov)[static_cast<std::size_t>(i)];
            c.gm_sigma_radps(i) = l.sigma_radps;
            c.gm_sigma_sigma(i) = l.sigma_sigma_radps;
            c.gm_beta_per_s(i) = l.beta_per_s;
            c.gm_beta_sigma(i) = l.beta_sigma_per_s;
            c.gm_beta_low_per_s(i) = l.beta_low_per_s;
            c.gm_beta_high_per_s(i) = l.beta_high_per_s;
        }
    }
    return c;
}

}  // namespace imuwb::calib
