// SPDX-License-Identifier: GPL-3.0-or-later
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cstdio>
#include <numbers>
#include <random>
#include <string>

#include "imuwb/ekf_parameters.h"
#include "imuwb/evaluation.h"
#include "imuwb/filter_factory.h"
#include "imuwb/orientation_error.h"
#include "imuwb/sim/simulator.h"

using namespace imuwb;

namespace {
constexpr double kDeg = std::numbers::pi / 180.0;

sim::SimulatedSession simulated(const std::string& scenario, double duration_s,
                                unsigned long seed = 3) {
    sim::SimulationSpec spec;
    spec.scenario = scenario;
    spec.duration_s = duration_s;
    spec.seed = seed;
    return sim::simulate(spec);
}
}  // namespace

TEST(Filters, FactoryKnowsEveryNameAndRejectsOthers) {
    for (const auto& name : filterNames()) EXPECT_EQ(makeFilter(name)->name(), name);
    EXPECT_THROW(makeFilter("kalman"), std::invalid_argument);
}

TEST(Filters, StaticConvergenceFromAWrongStart) {
    // The filter starts from a guess 40 deg off (first sample from another attitude), then
    // sees the true static board.
    const auto sim = simulated("static", 60.0);
    Session s = sim.session;
    const Quat wrong = quatFromEuler({0.5, -0.4, 1.5});
    s.samples[0].acc_mps2 = specificForceAtRest_mps2(wrong);
    s.samples[0].mag_uT = wrong.conjugate() * sim.sensor.earth_field_ned_uT;
    for (const std::string name : {"paper", "paper-naive", "robust"}) {
        const auto filter = makeFilter(name);
        AttitudeEkfConfig cfg = defaultEkfConfig(name);
        cfg.mag_reference_ned_uT = sim.sensor.earth_field_ned_uT;
        AttitudeEkf ekf(cfg);
        const std::vector<Quat> est = runFilter(ekf, s.samples);
        EXPECT_GT(orientationError(est[1], s.truth[1]).total_rad, 20.0 * kDeg) << name;
        const OrientationError e = orientationError(est.back(), s.truth.back());
        EXPECT_LT(e.inclination_rad, 0.5 * kDeg) << name;
        EXPECT_LT(e.heading_rad, 2.0 * kDeg) << name;
    }
}

TEST(Filters, BiasConvergesWithinTumbleMinute) {
    // The filters told the board's gyro noise and bias model, as a calibration provides them.
    const auto sim = simulated("tumble", 60.0, 5);
    const sim::GyroErrors& gyro = sim.sensor.gyro;
    for (const std::string name : {"paper", "robust"}) {
        AttitudeEkfConfig cfg = defaultEkfConfig(name);
        cfg.gyro_noise_density_radps_sqrthz = 2.0 * gyro.noise_density_radps_sqrthz;
        cfg.bias_beta_per_s = gyro.beta_per_s;
        cfg.bias_sigma_radps = gyro.bias_sigma_radps;
        cfg.initial_bias_sigma_radps = 0.02;  // the turn-on bias is unknown
        cfg.acc_noise_mps2 = 0.1;             // the board's noise with a margin
        cfg.mag_noise_uT = 1.0;
        cfg.robust.heading_noise_rad = 0.05;
        const auto filter = makeFilter(cfg);
        runFilter(*filter, sim.session.samples);
        const Vec3 err = filter->gyroBias_radps() - sim.session.true_gyro_bias_radps.back();
        EXPECT_LT(err.cwiseAbs().maxCoeff(), 0.05 * kDeg)
            << name << ": bias error " << (err / kDeg).transpose() << " deg/s, true "
            << (sim.session.true_gyro_bias_radps.back() / kDeg).transpose();
    }
}

TEST(Filters, CovarianceStaysSymmetricPositiveSemiDefinite) {
    const auto sim = simulated("hover", 60.0);
    AttitudeEkf ekf(defaultEkfConfig("robust"));
    for (const ImuSample& s : sim.session.samples) {
        ekf.update(s);
        // Symmetry is restored exactly every few steps; in between it holds to rounding.
        const ekf::Matrix7 p = ekf.covariance();
        ASSERT_LE((p - p.transpose()).cwiseAbs().maxCoeff(), 1e-12 * p.cwiseAbs().maxCoeff());
        // The error covariance's padding (attitude_ekf_state.h) stays exactly zero.
        const ErrorCovariance& stored = ekf.state().p;
        ASSERT_EQ(stored.row(3).cwiseAbs().maxCoeff() + stored.row(7).cwiseAbs().maxCoeff() +
                      stored.col(3).cwiseAbs().maxCoeff() + stored.col(7).cwiseAbs().maxCoeff(),
                  0.0);
    }
    const Eigen::SelfAdjointEigenSolver<ekf::Matrix7> eig(ekf.covariance());
    EXPECT_GT(eig.eigenvalues().minCoeff(), -1e-15);
}

TEST(Filters, HeadingOnlyMagnetometerDoesNotTilt) {
    // A field disturbed in its vertical direction only: the paper's 3-axis update tilts the
    // estimate, the robust heading-only update must not.
    const auto sim = simulated("static", 30.0);
    Session s = sim.session;
    for (std::size_t i = s.samples.size() / 3; i < s.samples.size(); ++i) {
        const Quat& q = s.truth[i];
        const Vec3 disturbed_ned = sim.sensor.earth_field_ned_uT + Vec3(0.0, 0.0, 2.0);
        s.samples[i].mag_uT = q.conjugate() * disturbed_ned;
    }
    AttitudeEkfConfig cfg = defaultEkfConfig("robust");
    cfg.robust.mag_disturbance_gate = false;  // small disturbance: must be harmless anyway
    AttitudeEkf robust(cfg);
    const auto est = runFilter(robust, s.samples);
    EXPECT_LT(orientationError(est.back(), s.truth.back()).inclination_rad, 0.2 * kDeg);
}

TEST(Filters, GyroIntegrationDriftsWithTheBias) {
    const auto sim = simulated("static", 60.0);
    const auto gyro = makeFilter("gyro");
    const auto est = runFilter(*gyro, sim.session.samples);
    const double drift = orientationError(est.back(), sim.session.truth.back()).total_rad;
    // 60 s of an uncorrected turn-on bias of 0.5 deg/s std (seed 3 draws about 0.4 deg/s).
    EXPECT_GT(drift, 5.0 * kDeg);
    const auto ekf = makeFilter("paper");
    const auto est2 = runFilter(*ekf, sim.session.samples);
    EXPECT_LT(orientationError(est2.back(), sim.session.truth.back()).total_rad, 1.0 * kDeg);
}

TEST(Filters, LearnsTheEarthFieldFromTheFirstSecond) {
    const auto sim = simulated("static", 5.0);
    AttitudeEkf ekf(defaultEkfConfig("paper"));
    runFilter(ekf, sim.session.samples);
    ASSERT_TRUE(ekf.magneticReference_uT().has_value());
    const Vec3 ref = *ekf.magneticReference_uT();
    const Vec3 truth = sim.sensor.earth_field_ned_uT;
    EXPECT_NEAR(ref.norm(), truth.norm(), 0.3);
    EXPECT_NEAR(std::atan2(ref.z(), ref.head<2>().norm()),
                std::atan2(truth.z(), truth.head<2>().norm()), 0.5 * kDeg);
    EXPECT_EQ(ref.y(), 0.0);
}

TEST(Filters, SaturationGuardLimitsTheErrorOfAClippedGyro) {
    // A gyro with a tiny range clips the tumble's rates; without the guard the filter trusts
    // the clipped integration and falls behind, with it the accelerometer and magnetometer
    // take over while the axis is at full scale.
    auto sim = simulated("tumble", 60.0, 2);
    constexpr double range = 0.35;
    std::size_t clipped = 0;
    for (ImuSample& s : sim.session.samples)
        for (int k = 0; k < 3; ++k)
            if (std::abs(s.gyro_radps(k)) > range) {
                s.gyro_radps(k) = std::copysign(range, s.gyro_radps(k));
                ++clipped;
            }
    ASSERT_GT(clipped, 500u);
    double rmse[2];
    for (int guard = 0; guard < 2; ++guard) {
        AttitudeEkfConfig cfg = defaultEkfConfig("robust");
        cfg.gate.gyro_range_radps = range;
        cfg.robust.gyro_saturation_guard = guard == 1;
        AttitudeEkf ekf(cfg);
        rmse[guard] = evaluate(ekf, sim.session).total_rmse_deg;
    }
    std::printf("without guard %.2f deg, with %.2f deg\n", rmse[0], rmse[1]);
    EXPECT_LT(rmse[1], 0.5 * rmse[0]) << "without guard " << rmse[0] << " deg, with " << rmse[1];
}

// A replay runs a copy of the filters forward on a worker thread (replay_session.h): the copy
// must go on exactly as the original would, and leave the original alone.
TEST(Filters, CloneGoesOnAsTheOriginalWould) {
    const auto sim = simulated("tumble", 20.0);
    const auto& samples = sim.session.samples;
    const std::size_t half = samples.size() / 2;
    for (const auto& name : filterNames()) {
        const auto original = makeFilter(name);
        for (std::size_t i = 0; i < half; ++i) original->update(samples[i]);
        const auto copy = original->clone();
        EXPECT_EQ(copy->name(), name);
        const Quat at_half = original->attitude();
        for (std::size_t i = half; i < samples.size(); ++i) copy->update(samples[i]);
        EXPECT_LT(original->attitude().angularDistance(at_half), 1e-15) << name;
        for (std::size_t i = half; i < samples.size(); ++i) original->update(samples[i]);
        EXPECT_LT(copy->attitude().angularDistance(original->attitude()), 1e-15) << name;
        EXPECT_LT((copy->gyroBias_radps() - original->gyroBias_radps()).norm(), 1e-15) << name;
        EXPECT_GT(copy->attitude().angularDistance(at_half), 1e-3) << name;
    }
}

// A vibrating board whose accelerometer also carries a sustained error (a flying frame's
// acceleration, or rectified vibration): 15 s of 4 m/s^2 of white vibration and a steady
// 1 m/s^2 along X. The measured vibration enters R and the accelerometer is doubted.
TEST(Filters, VibrationIsNoise) {
    auto sim = simulated("static", 30.0, 2);
    std::mt19937_64 rng(9);
    std::normal_distribution<double> vibration(0.0, 4.0);
    for (ImuSample& s : sim.session.samples)
        if (s.t_s > 10.0 && s.t_s < 25.0)
            s.acc_mps2 += Vec3(1.0 + vibration(rng), vibration(rng), vibration(rng));
    double inclination[2];
    for (int trust = 0; trust < 2; ++trust) {
        AttitudeEkfConfig cfg = defaultEkfConfig("robust");
        cfg.trust.vibration_noise = trust == 1;
        cfg.trust.doubted_teaches_no_bias = trust == 1;
        AttitudeEkf ekf(cfg);
        std::size_t doubted = 0, vibrating = 0;
        for (const ImuSample& s : sim.session.samples) {
            ekf.update(s);
            if (s.t_s > 12.0 && s.t_s < 25.0) {
                ++vibrating;
                doubted += ekf.state().acc_weight.doubted;
            }
            if (s.t_s < 25.0)
                inclination[trust] =
                    orientationError(ekf.attitude(), sim.session.truth.front()).inclination_rad;
        }
        if (trust == 1) {
            EXPECT_EQ(doubted, vibrating);
        }
    }
    // At the end of the disturbance: the steady 1 m/s^2 (6 deg if taken as gravity) costs
    // a third as much.
    EXPECT_LT(inclination[1], 0.4 * inclination[0])
        << inclination[0] / kDeg << " -> " << inclination[1] / kDeg << " deg";
}

// A doubted accelerometer teaches no gyro bias: with nothing else to teach it (no magnetometer,
// no rest detection) the bias estimate only decays, b(t) = exp(-beta t) b(0), exactly.
TEST(Filters, DoubtedAccelerometerTeachesNoBias) {
    auto sim = simulated("static", 20.0, 2);
    std::mt19937_64 rng(9);
    std::normal_distribution<double> vibration(0.0, 4.0);
    for (ImuSample& s : sim.session.samples) {
        s.mag_uT.setZero();
        if (s.t_s > 10.0) s.acc_mps2 += Vec3(1.0 + vibration(rng), vibration(rng), vibration(rng));
    }
    AttitudeEkfConfig cfg = defaultEkfConfig("paper");
    cfg.initial_bias_sigma_radps = 0.05;  // so that the first 10 s learn a bias to keep
    AttitudeEkf ekf(cfg);
    Vec3 bias_at_11s = Vec3::Zero();
    double t_11 = 0.0;
    for (const ImuSample& s : sim.session.samples) {
        ekf.update(s);
        if (s.t_s <= 11.0) {
            bias_at_11s = ekf.gyroBias_radps();
            t_11 = s.t_s;
        } else {
            ASSERT_TRUE(ekf.state().acc_weight.doubted) << s.t_s;
        }
    }
    ASSERT_GT(bias_at_11s.norm(), 0.1 * kDeg);
    const double t = sim.session.samples.back().t_s - t_11;
    const Vec3 decayed =
        (-cfg.bias_beta_per_s * t).array().exp().matrix().cwiseProduct(bias_at_11s);
    EXPECT_LT((ekf.gyroBias_radps() - decayed).norm(), 1e-9);
}

// Samples at the accelerometer's range carry clipped, rectified force: the accelerometer is not
// used for clipping_holdoff_s after the last of them. During the hold-off the filter runs as if
// the accelerometer had sent nothing.
TEST(Filters, ClippingHoldsOffTheAccelerometer) {
    const auto clean = simulated("static", 20.0, 2);
    const double range = SampleGateConfig{}.acc_range_mps2;
    for (const std::string name : {"paper", "robust"}) {
        const AttitudeEkfConfig cfg = defaultEkfConfig(name);
        Session clipped = clean.session, silent = clean.session;
        for (std::size_t i = 0; i < clipped.samples.size(); ++i) {
            const double t = clipped.samples[i].t_s;
            if (t > 10.0 && t < 10.05) clipped.samples[i].acc_mps2 = Vec3(0.0, range, -range);
            if (t > 10.0 && t < 10.05 + cfg.trust.clipping_holdoff_s - 0.011)
                silent.samples[i].acc_mps2.setZero();  // no reading
        }
        AttitudeEkf a(cfg), b(cfg);
        double holdoff_seen = 0.0, apart = 0.0;
        for (std::size_t i = 0; i < clipped.samples.size(); ++i) {
            a.update(clipped.samples[i]);
            b.update(silent.samples[i]);
            holdoff_seen = std::max(holdoff_seen, a.state().acc_weight.clipping_holdoff_s);
            if (clipped.samples[i].t_s < 11.0)
                apart = std::max(apart, a.attitude().angularDistance(b.attitude()));
        }
        EXPECT_GT(holdoff_seen, 0.9) << name;
        EXPECT_LT(apart, 1e-9) << name;
    }
}

// A magnetometer slower than the IMU: the first samples have no reading. The heading comes from
// the first reading, and until then the filter reports no attitude.
TEST(Filters, HeadingFromTheFirstFieldReading) {
    auto sim = simulated("static", 10.0, 2);  // the board sits at 30 deg of yaw
    for (ImuSample& s : sim.session.samples)
        if (s.t_s < 0.5 || std::fmod(s.t_s, 0.5) > 0.011) s.mag_uT.setZero();  // 2 Hz readings
    for (const auto& name : filterNames()) {
        const auto filter = makeFilter(name);
        const std::vector<Quat> est = runFilter(*filter, sim.session.samples);
        for (std::size_t i = 0; i < est.size(); ++i) {
            const double t = sim.session.samples[i].t_s;
            if (t < 0.49) {
                EXPECT_TRUE(isMissing(est[i])) << name << " at " << t;
            }
            if (t > 0.5 && t < 0.6) {
                ASSERT_FALSE(isMissing(est[i])) << name << " at " << t;
                EXPECT_LT(orientationError(est[i], sim.session.truth[i]).heading_rad, 1.0 * kDeg)
                    << name << " at " << t;
            }
        }
    }
}

namespace {
// Robust on a still board: when rest was first found (-1: never) and how far its bias
// estimate is from the truth at the end, with the same checks for every case.
void expectRestFoundAndBiasLearned(const sim::SimulationSpec& spec, const std::string& label) {
    const auto sim = sim::simulate(spec);
    AttitudeEkf ekf(defaultEkfConfig("robust"));
    double first_rest_s = -1.0;
    for (const ImuSample& s : sim.session.samples) {
        ekf.update(s);
        if (first_rest_s < 0.0 && ekf.atRest()) first_rest_s = s.t_s;
    }
    const Vec3 true_bias = sim.session.true_gyro_bias_radps.back();
    const double error_deg_s = (ekf.gyroBias_radps() - true_bias).norm() * 180.0 / M_PI;
    std::printf("%s: rest from %.2f s, bias error %.3f deg/s (bias %.2f deg/s)\n", label.c_str(),
                first_rest_s, error_deg_s, true_bias.norm() * 180.0 / M_PI);
    EXPECT_GE(first_rest_s, 0.0) << label;
    EXPECT_LT(first_rest_s, 2.5) << label;
    EXPECT_LT(error_deg_s, 0.05) << label;
}

sim::SimulationSpec stillBoard(double rate_hz) {
    sim::SimulationSpec spec;
    spec.scenario = "static";
    spec.rate_hz = rate_hz;
    spec.duration_s = 5.0;
    spec.seed = 5;
    return spec;
}

}  // namespace

// Rest is a property of the board, not of the sample rate. A still board at 1 kHz carries
// sqrt(10) times the per-sample gyro noise of one at 100 Hz; compared sample by sample with
// the threshold, rest was never found at 1 kHz (a sample above it restarts the wait), and the
// turn-on bias that the vibrating hover's three still seconds should teach was never learned.
TEST(Filters, RestIsFoundAtAnySampleRate) {
    for (const double rate_hz : {100.0, 1000.0})
        expectRestFoundAndBiasLearned(stillBoard(rate_hz),
                                      std::to_string(static_cast<int>(rate_hz)) + " Hz");
}

// The rest test compares the rate with the bias estimate; before the bias is learned that
// difference is the bias itself. A board that turned on with more bias than the threshold
// (1.3 deg/s) was never at rest, and robust never learned the bias the rest is there to teach
// (a simulated hover with 1.07-1.24 deg/s of turn-on bias lost 10-15 deg of inclination).
// Up to what its own uncertainty allows (3 sigma of the bias prior), the bias is no motion.
TEST(Filters, RestIsFoundBeforeTheBiasIsKnown) {
    sim::SimulationSpec spec = stillBoard(100.0);
    spec.gyro_turn_on_bias_dps = 0.8;  // per axis: 1.39 deg/s in all
    expectRestFoundAndBiasLearned(spec, "1.39 deg/s of turn-on bias");
}

// The simulated vibrating multirotor (seconds-long accelerations, motor vibration, clipping
// bursts), at a low and a high rate; the target is 1.5 deg for both filters. Robust had
// 5.6 deg of inclination RMSE on it, then 1.8 / 2.4 deg at 250 / 1000 Hz: its gyro bias
// estimate decayed with a 380 s correlation time while the doubted accelerometer taught none
// (and at 1 kHz rest was never found on the ground). Paper had 1.6 / 3.3 deg while its
// accelerometer was weighed by the norm's kinetic term alone, which a horizontal acceleration
// hardly moves.
TEST(Filters, VibratingHoverKeepsTheTilt) {
    for (const char* filter : {"robust", "paper"}) {
        for (const double rate_hz : {250.0, 1000.0}) {
            sim::SimulationSpec spec;
            spec.scenario = "vibrating-hover";
            spec.rate_hz = rate_hz;
            const auto sim = sim::simulate(spec);
            const EvaluationResult r = evaluate(*makeFilter(filter), sim.session);
            std::printf("%s on vibrating-hover at %.0f Hz: inclination %.2f deg (p99 %.2f)\n",
                        filter, rate_hz, r.inclination_rmse_deg, r.inclination_p99_deg);
            EXPECT_LT(r.inclination_rmse_deg, 1.5) << filter << " at " << rate_hz << " Hz";
            EXPECT_LT(r.inclination_p99_deg, 5.0) << filter << " at " << rate_hz << " Hz";
        }
    }
}

// A gyro bias the filter has not learned tilts the estimate, and the tilt is itself a
// sustained innovation: with the sustained level's growth unbounded, R grew with the error, the
// doubted accelerometer taught no bias, and the error grew on. Measured on simulated hovers
// (100 Hz, 120 s, a calibrated board's turn-on bias of 0.4-1.2 deg/s): robust 82 and 63 deg of
// inclination RMSE on seeds 3 and 6, paper 54 on seed 5, while |f| stayed within 3 % of g.
TEST(Filters, AnUnlearnedBiasDoesNotShutTheAccelerometerOut) {
    for (const char* filter : {"robust", "paper"}) {
        for (const unsigned long seed : {3UL, 5UL, 6UL}) {
            sim::SimulationSpec spec;
            spec.scenario = "hover";
            spec.duration_s = 120.0;
            spec.rate_hz = 100.0;
            spec.sensor_profile = "calibrated";
            spec.seed = seed;
            const auto sim = sim::simulate(spec);
            const EvaluationResult r = evaluate(*makeFilter(filter), sim.session);
            std::printf("%s on hover seed %lu: inclination %.2f deg (max %.2f)\n", filter, seed,
                        r.inclination_rmse_deg, r.inclination_max_deg);
            // Robust finds rest before its bias is known (RestIsFoundBeforeTheBiasIsKnown) and
            // learns it on the ground; paper learns it from the accelerometer in flight.
            const double limit_deg = std::string(filter) == "robust" ? 3.0 : 10.0;
            EXPECT_LT(r.inclination_rmse_deg, limit_deg) << filter << ", seed " << seed;
        }
    }
}

// Every parameter a user can set has a stated range; outside it the value is refused with the
// parameter's name and range, and the configuration is unchanged.
TEST(Filters, ParametersOutsideTheirRangeAreRefused) {
    AttitudeEkfConfig c = defaultEkfConfig("robust");
    const AttitudeEkfConfig before = c;
    for (const char* bad : {"gyro_noise_density=-5", "gyro_noise_density=0", "acc_noise=1e9",
                            "mag_heading_only=0.5", "mag_dip_tolerance=2", "rest_time=nan",
                            "gravity_direction_accuracy=0", "max_sustained_inflation=0.5"}) {
        try {
            setEkfParameter(c, bad);
            ADD_FAILURE() << bad << " was accepted";
        } catch (const std::invalid_argument& e) {
            const std::string name = std::string(bad).substr(0, std::string(bad).find('='));
            EXPECT_NE(std::string(e.what()).find(name), std::string::npos) << e.what();
        }
    }
    EXPECT_EQ(c.gyro_noise_density_radps_sqrthz, before.gyro_noise_density_radps_sqrthz);
    EXPECT_EQ(c.robust.mag_heading_only, before.robust.mag_heading_only);
    setEkfParameter(c, "gyro_noise_density=0.01");
    EXPECT_EQ(c.gyro_noise_density_radps_sqrthz, 0.01);
    for (const EkfParameter& p : ekfParameters()) {
        EXPECT_LE(p.min, p.max) << p.name;
        // The defaults of every filter lie inside the ranges.
        for (const char* name : {"paper", "paper-naive", "robust"}) {
            const double v = p.get(defaultEkfConfig(name));
            EXPECT_TRUE(v >= p.min && v <= p.max) << name << " " << p.name << " = " << v;
        }
    }
}
