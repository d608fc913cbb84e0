// SPDX-License-Identifier: GPL-3.0-or-later
// AttitudeEkf against a plain dense EKF written from the model functions of ekf_model.h (which
// test_ekf_model checks against numeric derivatives): the same filter in textbook form, with a
// dense 7 x 7 P, F from processJacobian(), batch 3-row vector updates with S^-1, the Joseph
// form, and q / |q| with P through its Jacobian after each vector update. AttitudeEkf's
// covariance of the error state in the tangent space of q (attitude_ekf_state.h), its two-row
// updates and column kernels must give the same numbers (test_batch_update checks the update's
// other gain shapes).
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "imuwb/attitude_ekf.h"
#include "imuwb/filter_factory.h"
#include "imuwb/sim/simulator.h"

using namespace imuwb;

namespace {

class DenseReferenceEkf {
  public:
    DenseReferenceEkf(const AttitudeEkfConfig& c, const ekf::State& x0, const ekf::Matrix7& p0,
                      const Vec3& first_acc)
        : c_(c), x_(x0), p_(p0), lowpass_acc_(first_acc) {
        // The filter's vibration measure starts after its first sample.
        (void)first_acc;
    }

    void step(const ImuSample& s, double dt) {
        predict(s.gyro_radps, dt);
        accelerometer(s.acc_mps2, dt);
        // A magnetometer slower than the IMU (a zero reading: none this sample) has its noise
        // scaled by the time since its last reading, at most 1 s.
        mag_interval_ += dt;
        if (s.mag_uT.squaredNorm() > 0.0) {
            magnetometer(s.mag_uT, std::min(mag_interval_, 1.0));
            mag_interval_ = 0.0;
        }
    }
    const ekf::State& x() const { return x_; }
    const ekf::Matrix7& p() const { return p_; }

  private:
    void predict(const Vec3& gyro, double dt) {
        const ekf::Matrix7 f = ekf::processJacobian(x_, gyro, dt, c_.bias_beta_per_s);
        x_ = ekf::propagateState(x_, gyro, dt, c_.bias_beta_per_s);
        const Eigen::Vector4d q = x_.head<4>();
        ekf::Matrix7 q_noise = ekf::Matrix7::Zero();
        const double n = c_.gyro_noise_density_radps_sqrthz;
        // Rate white noise through dq/dt = 1/2 q (x) [0, n]: (N^2 dt / 4)(I - q q^T).
        q_noise.topLeftCorner<4, 4>() =
            0.25 * n * n * dt * (Eigen::Matrix4d::Identity() - q * q.transpose());
        for (int i = 0; i < 3; ++i) {
            const double decay = std::exp(-c_.bias_beta_per_s(i) * dt);
            q_noise(4 + i, 4 + i) =
                c_.bias_sigma_radps(i) * c_.bias_sigma_radps(i) * (1.0 - decay * decay);
        }
        p_ = f * p_ * f.transpose() + q_noise;
    }

    // The field's norm and dip departures from the reference add to R; twice the still
    // sensor's R teaches no bias.
    void magnetometer(const Vec3& m, double dt) {
        const Vec3 reference = *c_.mag_reference_ned_uT;
        const double still = c_.mag_noise_uT * c_.mag_noise_uT * 0.01 / dt;
        double r = still;
        if (c_.trust.magnetic_disturbance_noise) {
            const Vec3 e = ekf::fromVector(x_.head<4>()) * m;
            const double dip = std::atan2(e.z(), e.head<2>().norm());
            const double reference_dip = std::atan2(reference.z(), reference.head<2>().norm());
            const double norm_difference = e.norm() - reference.norm();
            const double dip_difference = reference.norm() * std::sin(dip - reference_dip);
            r += norm_difference * norm_difference + dip_difference * dip_difference;
        }
        vectorUpdate(m, reference, r, still, field_level_, c_.trust.field_direction_accuracy_rad,
                     dt);
    }

    // The paper's kinetic-acceleration noise: R = sigma^2 + (lambda e_norm)^2 (+ jerk term),
    // per sample, plus the vibration variance from second differences; an R beyond twice the
    // still sensor's teaches no bias.
    void accelerometer(const Vec3& f, double dt) {
        // At the range (16 g): no update for clipping_holdoff_s, the vibration measure restarts.
        if (f.cwiseAbs().maxCoeff() >= 0.999 * c_.gate.acc_range_mps2) {
            holdoff_ = c_.trust.clipping_holdoff_s;
            history_.clear();
            return;
        }
        if (history_.size() == 2) {
            const double v = (f - 2.0 * history_[1] + history_[0]).squaredNorm() / 18.0;
            vibration_ += std::min(1.0, dt / 1.0) * (v - vibration_);
            history_.erase(history_.begin());
        }
        history_.push_back(f);
        if (holdoff_ > 0.0) {
            holdoff_ -= dt;
            return;
        }
        const Vec3 previous = lowpass_acc_;
        lowpass_acc_ += dt / (c_.kinetic.lowpass_s + dt) * (f - lowpass_acc_);
        const double decay = std::exp(-dt / c_.kinetic.memory_s);
        norm_peak_ =
            std::max(std::abs(lowpass_acc_.norm() - kStandardGravity_mps2), norm_peak_ * decay);
        jerk_peak_ = std::max((lowpass_acc_ - previous).norm() / dt, jerk_peak_ * decay);
        double sigma2 = c_.acc_noise_mps2 * c_.acc_noise_mps2;
        if (c_.kinetic.enabled) {
            const double en = c_.kinetic.norm_gain * norm_peak_;
            const double ej = c_.kinetic.jerk_gain_s * jerk_peak_;
            sigma2 += en * en + ej * ej;
        }
        double r = sigma2 * 0.01 / dt;
        if (c_.trust.vibration_noise) r += vibration_;
        const double still = c_.acc_noise_mps2 * c_.acc_noise_mps2 * 0.01 / dt;
        vectorUpdate(f, Vec3(0.0, 0.0, -kStandardGravity_mps2), r, still, gravity_level_,
                     c_.trust.gravity_direction_accuracy_rad, dt);
    }

    // The sustained-innovation level (mean square over the window of the angle between the
    // reading and its prediction, beyond the prediction's own variance, both across the
    // predicted direction p) multiplies R by min(max, 1 + excess / accuracy^2)^2; an R beyond twice
    // the still sensor's teaches no bias.
    void vectorUpdate(const Vec3& z, const Vec3& v_earth, double r, double still, double& level,
                      double accuracy, double dt) {
        Eigen::Matrix<double, 3, 7> h = Eigen::Matrix<double, 3, 7>::Zero();
        h.leftCols<4>() = ekf::bodyVectorJacobian(x_.head<4>(), v_earth);
        const Vec3 predicted = ekf::bodyVector(x_.head<4>(), v_earth);
        const Vec3 innovation = z - predicted;
        if (c_.trust.sustained_window_s > 0.0 && accuracy > 0.0) {
            const Eigen::Matrix3d across =
                Eigen::Matrix3d::Identity() -
                predicted * predicted.transpose() / predicted.squaredNorm();
            const double angle2 = (across * innovation).squaredNorm() / predicted.squaredNorm();
            const double own =
                (across * h * p_ * h.transpose() * across).trace() / predicted.squaredNorm();
            level += std::min(1.0, dt / c_.trust.sustained_window_s) * (angle2 - level);
            const double grow = std::min(c_.trust.max_sustained_inflation,
                                         1.0 + std::max(0.0, level - own) / (accuracy * accuracy));
            r *= grow * grow;
        }
        const bool learn_bias = !(c_.trust.doubted_teaches_no_bias && r > 2.0 * still);
        const Eigen::Matrix3d s = h * p_ * h.transpose() + r * Eigen::Matrix3d::Identity();
        Eigen::Matrix<double, 7, 3> k = p_ * h.transpose() * s.inverse();
        if (!learn_bias) k.bottomRows<3>().setZero();
        x_ += k * innovation;
        const ekf::Matrix7 i_kh = ekf::Matrix7::Identity() - k * h;
        p_ = i_kh * p_ * i_kh.transpose() + r * k * k.transpose();
        normalise();
    }

    void normalise() {
        const double n = x_.head<4>().norm();
        x_.head<4>() /= n;
        const Eigen::Vector4d q = x_.head<4>();
        ekf::Matrix7 j = ekf::Matrix7::Identity();
        j.topLeftCorner<4, 4>() = (Eigen::Matrix4d::Identity() - q * q.transpose()) / n;
        p_ = j * p_ * j.transpose();
    }

    AttitudeEkfConfig c_;
    ekf::State x_;
    ekf::Matrix7 p_;
    Vec3 lowpass_acc_;
    double norm_peak_ = 0.0, jerk_peak_ = 0.0;
    std::vector<Vec3> history_;  // the last two raw specific forces
    double vibration_ = 0.0;
    double holdoff_ = 0.0;
    double gravity_level_ = 0.0, field_level_ = 0.0;  // sustained-innovation levels [rad^2]
    double mag_interval_ = 0.0;                       // since the last field reading [s]
};

struct Divergence {
    double attitude_rad = 0.0, bias_radps = 0.0, covariance_relative = 0.0;
};

// `mag_every`: the magnetometer reads on every this many IMU samples only (zero between).
Divergence compareStepByStep(AttitudeEkfConfig config, const std::string& scenario,
                             const std::string& sensor, double rate_hz = 100.0,
                             std::size_t mag_every = 1) {
    sim::SimulationSpec spec;
    spec.scenario = scenario;
    spec.rate_hz = rate_hz;
    spec.duration_s = scenario == "vibrating-hover" ? 0.0 : 40.0;
    spec.seed = 7;
    spec.sensor_profile = sensor;
    sim::SimulatedSession sim = sim::simulate(spec);
    config.mag_reference_ned_uT = sim.sensor.earth_field_ned_uT;
    // The reference is the EKF's algebra; the magnetometer's delay (MagnetometerDelay) turns a
    // reading, and the gyro's scale (GyroScale) a rate, before the EKF sees it, and each has its
    // own tests (test_magnetometer_timing, test_gyro_scale).
    config.mag_delay.estimate = false;
    config.gyro_scale.estimate = false;
    AttitudeEkf filter(config);
    auto& samples = sim.session.samples;
    for (std::size_t i = 0; i < samples.size(); ++i)
        if (i % mag_every != 0) samples[i].mag_uT.setZero();
    filter.update(samples[0]);
    ekf::State x0;
    x0 << ekf::toVector(filter.attitude()), filter.gyroBias_radps();
    DenseReferenceEkf reference(config, x0, filter.covariance(), samples[0].acc_mps2);
    Divergence worst;
    for (std::size_t i = 1; i < samples.size(); ++i) {
        filter.update(samples[i]);
        reference.step(samples[i], samples[i].t_s - samples[i - 1].t_s);
        const Quat qr = ekf::fromVector(reference.x().head<4>());
        worst.attitude_rad = std::max(worst.attitude_rad, filter.attitude().angularDistance(qr));
        worst.bias_radps =
            std::max(worst.bias_radps, (filter.gyroBias_radps() - reference.x().tail<3>()).norm());
        worst.covariance_relative =
            std::max(worst.covariance_relative,
                     (filter.covariance() - reference.p()).norm() / reference.p().norm());
    }
    std::printf("%s on %s at %g Hz (%s): attitude %.1e rad, bias %.1e rad/s, covariance %.1e\n",
                config.name.c_str(), scenario.c_str(), rate_hz, sensor.c_str(), worst.attitude_rad,
                worst.bias_radps, worst.covariance_relative);
    return worst;
}

}  // namespace

TEST(EkfAgainstDenseReference, PaperOnATumbleAndAFlight) {
    for (const char* scenario : {"tumble", "hover", "paper-linear-accel"}) {
        const Divergence d = compareStepByStep(defaultEkfConfig("paper"), scenario, "calibrated");
        EXPECT_LT(d.attitude_rad, 1e-11) << scenario;
        EXPECT_LT(d.bias_radps, 1e-12) << scenario;
        EXPECT_LT(d.covariance_relative, 1e-10) << scenario;
    }
}

TEST(EkfAgainstDenseReference, NaiveAndJerkTermsOnAnUncalibratedBoard) {
    AttitudeEkfConfig with_jerk = defaultEkfConfig("paper");
    with_jerk.kinetic.jerk_gain_s = 0.05;
    for (const AttitudeEkfConfig& config : {defaultEkfConfig("paper-naive"), with_jerk}) {
        const Divergence d = compareStepByStep(config, "paper-linear-accel", "raw");
        EXPECT_LT(d.attitude_rad, 1e-11) << config.name;
        EXPECT_LT(d.bias_radps, 1e-12) << config.name;
        EXPECT_LT(d.covariance_relative, 1e-10) << config.name;
    }
}

// A vibrating multirotor with clipping bursts: the vibration noise, the doubted updates that
// teach no bias and the hold-off after clipping, step by step.
TEST(EkfAgainstDenseReference, PaperOnAVibratingClippingFlight) {
    const Divergence d =
        compareStepByStep(defaultEkfConfig("paper"), "vibrating-hover", "calibrated", 250.0);
    EXPECT_LT(d.attitude_rad, 1e-11);
    EXPECT_LT(d.bias_radps, 1e-12);
    EXPECT_LT(d.covariance_relative, 1e-10);
}

// A magnetometer at a quarter of the IMU's rate: its readings are weighed by their own interval
// (the filter keeps that interval's constants apart from the IMU step's).
TEST(EkfAgainstDenseReference, PaperWithAMagnetometerSlowerThanTheImu) {
    const Divergence d =
        compareStepByStep(defaultEkfConfig("paper"), "tumble", "calibrated", 200.0, 4);
    EXPECT_LT(d.attitude_rad, 1e-11);
    EXPECT_LT(d.bias_radps, 1e-12);
    EXPECT_LT(d.covariance_relative, 1e-10);
}
