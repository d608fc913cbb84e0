// SPDX-License-Identifier: GPL-3.0-or-later
#include <gtest/gtest.h>

#include <numbers>

#include "imuwb/frames.h"
#include "imuwb/orientation_error.h"

using namespace imuwb;

namespace {
constexpr double kDeg = std::numbers::pi / 180.0;
}

TEST(Frames, LevelBoardAtRestReadsMinusGravityOnZ) {
    const Vec3 f = specificForceAtRest_mps2(Quat::Identity());
    EXPECT_NEAR(f.x(), 0.0, 1e-12);
    EXPECT_NEAR(f.y(), 0.0, 1e-12);
    EXPECT_NEAR(f.z(), -kStandardGravity_mps2, 1e-12);
}

TEST(Frames, NoseUpPitchReadsPositiveX) {
    // Nose up by 30 deg: the X axis points partly up, so the accelerometer reads +g sin(30).
    const Quat q = quatFromEuler({0.0, 30.0 * kDeg, 0.0});
    const Vec3 f = specificForceAtRest_mps2(q);
    EXPECT_NEAR(f.x(), kStandardGravity_mps2 * 0.5, 1e-9);
    EXPECT_NEAR(f.y(), 0.0, 1e-9);
}

TEST(Frames, RightWingDownRollReadsNegativeY) {
    const Quat q = quatFromEuler({30.0 * kDeg, 0.0, 0.0});
    const Vec3 f = specificForceAtRest_mps2(q);
    EXPECT_NEAR(f.y(), -kStandardGravity_mps2 * 0.5, 1e-9);
}

TEST(Frames, BodyToEarthMapsForwardToHeading) {
    // Yaw 90 deg: the nose points east, so body X maps to NED +Y.
    const Quat q = quatFromEuler({0.0, 0.0, 90.0 * kDeg});
    const Vec3 nose = q * Vec3::UnitX();
    EXPECT_NEAR(nose.y(), 1.0, 1e-12);
}

TEST(Frames, EulerRoundTrip) {
    for (double r : {-170.0, -45.0, 0.0, 12.0, 179.0})
        for (double p : {-80.0, -10.0, 0.0, 33.0, 85.0})
            for (double y : {-179.0, -90.0, 0.0, 45.0, 170.0}) {
                const EulerZyx e = eulerFromQuat(quatFromEuler({r * kDeg, p * kDeg, y * kDeg}));
                EXPECT_NEAR(e.roll_rad, r * kDeg, 1e-9);
                EXPECT_NEAR(e.pitch_rad, p * kDeg, 1e-9);
                EXPECT_NEAR(e.yaw_rad, y * kDeg, 1e-9);
            }
}

TEST(Frames, EnuNedConversionIsItsOwnInverseAndSwapsAxes) {
    const Quat q = quatFromEuler({0.3, -0.2, 1.1});
    EXPECT_TRUE(nedToEnu(enuToNed(q)).isApprox(q, 1e-12) ||
                nedToEnu(enuToNed(q)).coeffs().isApprox(-q.coeffs(), 1e-12));
    // A body whose X points east in ENU (yaw 0 in ENU) points east in NED too: NED +Y.
    const Vec3 nose_ned = enuToNed(Quat::Identity()) * Vec3::UnitX();
    EXPECT_NEAR(nose_ned.y(), 1.0, 1e-12);
    EXPECT_TRUE(enuToNed(Vec3(1, 2, 3)).isApprox(Vec3(2, 1, -3)));
}

TEST(Frames, TriadRecoversAttitude) {
    const Vec3 field_ned(20.0, 0.0, 45.0);
    const Quat truth = quatFromEuler({0.4, -0.3, 2.0});
    const Vec3 f = specificForceAtRest_mps2(truth);
    const Vec3 m = truth.conjugate() * field_ned;
    const Quat est = attitudeFromAccMag(f, m);
    EXPECT_LT(orientationError(est, truth).total_rad, 1e-9);
    const EulerZyx tilt = eulerFromQuat(attitudeFromAcc(f));
    EXPECT_NEAR(tilt.roll_rad, 0.4, 1e-9);
    EXPECT_NEAR(tilt.pitch_rad, -0.3, 1e-9);
    EXPECT_NEAR(tilt.yaw_rad, 0.0, 1e-12);
}

TEST(OrientationError, SeparatesHeadingFromInclination) {
    const Quat truth = quatFromEuler({0.1, 0.2, 0.3});
    const Quat yawed = Quat(Eigen::AngleAxisd(5.0 * kDeg, Vec3::UnitZ())) * truth;
    OrientationError e = orientationError(yawed, truth);
    EXPECT_NEAR(e.heading_rad, 5.0 * kDeg, 1e-9);
    EXPECT_NEAR(e.inclination_rad, 0.0, 1e-7);
    EXPECT_NEAR(e.total_rad, 5.0 * kDeg, 1e-9);
    const Quat tilted = Quat(Eigen::AngleAxisd(3.0 * kDeg, Vec3::UnitX())) * truth;
    e = orientationError(tilted, truth);
    EXPECT_NEAR(e.inclination_rad, 3.0 * kDeg, 1e-9);
    EXPECT_NEAR(e.heading_rad, 0.0, 1e-9);
    // Sign of the quaternion does not matter.
    const Quat neg(-tilted.w(), -tilted.x(), -tilted.y(), -tilted.z());
    EXPECT_NEAR(orientationError(neg, truth).total_rad, 3.0 * kDeg, 1e-9);
}

TEST(OrientationError, StatisticsHelpers) {
    EXPECT_DOUBLE_EQ(rootMeanSquare({3.0, 4.0}), std::sqrt(12.5));
    EXPECT_DOUBLE_EQ(percentile({1.0, 2.0, 3.0, 4.0, 5.0}, 0.5), 3.0);
    EXPECT_DOUBLE_EQ(percentile({1.0, 2.0}, 1.0), 2.0);
    EXPECT_DOUBLE_EQ(rootMeanSquare({}), 0.0);
}
