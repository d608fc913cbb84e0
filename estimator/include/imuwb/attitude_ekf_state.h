// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Everything the attitude EKF (attitude_ekf.h) learns while it runs, in one value: reset() is
// `state_ = {}`, a clone is a copy. Every member has its initial value here and nowhere else.

#include <optional>

#include "imuwb/ekf_model.h"
#include "imuwb/frames.h"

namespace imuwb {

// P, padded to 8 x 8 with a zero last row and column so that every column is a whole number
// of SIMD registers (the 7 x 7 kernels run at half the speed).
using PaddedCovariance = Eigen::Matrix<double, 8, 8>;
using PaddedVector = Eigen::Matrix<double, 8, 1>;

struct AttitudeEkfState {
    bool initialised = false;
    // x = [q, b] (ekf_model.h) and its covariance.
    ekf::State x = (ekf::State() << 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0).finished();
    PaddedCovariance p = PaddedCovariance::Zero();
    double time_s = 0.0;
    int steps_since_symmetrisation = 0;

    // Constants of the process model that change only with dt (a fixed-rate stream computes
    // them once).
    struct StepConstants {
        double dt_s = -1.0;  // < 0: not computed yet
        Vec3 bias_decay = Vec3::Ones();
        Vec3 bias_noise = Vec3::Zero();
        double kinetic_decay = 1.0;
    } step;

    // The kinetic-acceleration measures of the paper's noise model.
    struct Kinetic {
        double norm_peak_mps2 = 0.0;
        double jerk_peak_mps3 = 0.0;
        Vec3 lowpass_acc_mps2 = Vec3::Zero();
        Vec3 last_acc_mps2 = Vec3::Zero();
    } kinetic;

    // The strapdown frame of the accelerometer low-pass: body to that frame, and the filtered
    // specific force in it.
    struct Strapdown {
        ekf::Quat4 q = ekf::Quat4(1.0, 0.0, 0.0, 0.0);
        Vec3 acc_mps2 = Vec3::Zero();
        bool started = false;
    } strapdown;

    // |g| as this accelerometer sees it (learned with the earth field).
    double gravity_mps2 = kStandardGravity_mps2;

    // The earth field m_r in NED [uT] once learned or adopted; while empty the configured one
    // (if any) applies.
    std::optional<Vec3> mag_reference_uT;
    struct FieldLearning {
        Vec3 field_sum_uT = Vec3::Zero();
        double acc_norm_sum_mps2 = 0.0;
        double time_s = 0.0;
        int count = 0;
    } learning;

    // The magnetic disturbance gate's tracking of a disturbed field.
    struct Disturbance {
        bool disturbed = false;
        double time_s = 0.0;
        Vec3 mean_uT = Vec3::Zero();
        double norm_mean_uT = 0.0;
        double norm_variance_uT2 = 0.0;
    } disturbance;

    // Rest detection.
    struct Rest {
        double duration_s = 0.0;
        Vec3 acc_mean_mps2 = Vec3::Zero();
    } rest;
};

}  // namespace imuwb
