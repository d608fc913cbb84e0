// SPDX-License-Identifier: GPL-3.0-or-later
// Issue 13, point 5: how the sensor sits on the board, as PX4's SENS_BOARD_ROT and ArduPilot's
// AHRS_ORIENTATION name it, or a custom matrix; applied before calibration.
#include <gtest/gtest.h>

#include "imuwb/calib/board_rotation.h"
#include "imuwb/calib/calibration_run.h"
#include "imuwb/sim/simulator.h"

using namespace imuwb;
using namespace imuwb::calib;

TEST(BoardRotation, NamedRotationsTurnTheAxesAsTheFlightControllersDo) {
    // PX4's rotate_3f: YAW_90 gives (-y, x, z), ROLL_180 (x, -y, -z), PITCH_90 (z, y, -x).
    const Vec3 v(1.0, 2.0, 3.0);
    EXPECT_TRUE((parseBoardRotation("px4:2").sensor_to_body * v).isApprox(Vec3(-2, 1, 3), 1e-12));
    EXPECT_TRUE((parseBoardRotation("px4:8").sensor_to_body * v).isApprox(Vec3(1, -2, -3), 1e-12));
    EXPECT_TRUE((parseBoardRotation("px4:24").sensor_to_body * v).isApprox(Vec3(3, 2, -1), 1e-12));
    EXPECT_EQ(parseBoardRotation("px4:10").description, "roll 180, yaw 90");
    // The tables agree up to 40 (38 to within its rounding) and differ at 41.
    for (int n = 0; n <= 40; ++n) {
        if (n == 38) continue;
        EXPECT_TRUE(
            parseBoardRotation("px4:" + std::to_string(n))
                .sensor_to_body.isApprox(
                    parseBoardRotation("ardupilot:" + std::to_string(n)).sensor_to_body, 1e-12))
            << n;
    }
    EXPECT_EQ(parseBoardRotation("ardupilot:41").description, "pitch 7");
    EXPECT_EQ(parseBoardRotation("px4:41").description, "roll 270, yaw 180");
}

TEST(BoardRotation, EveryTableEntryIsARotation) {
    std::size_t n = 0;
    for (const std::string& spec : namedBoardRotations("px4")) {
        const Eigen::Matrix3d r = parseBoardRotation(spec).sensor_to_body;
        EXPECT_TRUE((r * r.transpose()).isApprox(Eigen::Matrix3d::Identity(), 1e-12)) << spec;
        EXPECT_NEAR(r.determinant(), 1.0, 1e-12) << spec;
        ++n;
    }
    EXPECT_EQ(n, 48u);
    // The table has aliases: pitch 180 yaw 90 is roll 180 yaw 270.
    EXPECT_TRUE(parseBoardRotation("px4:26").sensor_to_body.isApprox(
        parseBoardRotation("px4:14").sensor_to_body, 1e-12));
}

TEST(BoardRotation, CustomFormsRoundTrip) {
    const BoardRotation rpy = parseBoardRotation("rpy:10,-20,135");
    const BoardRotation again = parseBoardRotation(matrixSpec(rpy.sensor_to_body));
    EXPECT_TRUE(again.sensor_to_body.isApprox(rpy.sensor_to_body, 1e-15));
    EXPECT_TRUE(parseBoardRotation("none").isIdentity());
}

TEST(BoardRotation, InvalidSpecsAreRefusedNamingTheRange) {
    for (const char* bad : {"px4:48", "ardupilot:42", "px4:-1", "px4:2x", "rpy:1,2", "rpy:0,0,400",
                            "matrix:1,0,0,0,1,0,0,0,-1", "matrix:1,0,0,0,1,0,0,0,2", "yaw90",
                            "euler:1,2,3", "rpy:a,b,c"}) {
        try {
            parseBoardRotation(bad);
            ADD_FAILURE() << bad << " accepted";
        } catch (const std::invalid_argument& e) {
            const std::string what = e.what();
            EXPECT_NE(what.find(bad), std::string::npos) << what;
            EXPECT_NE(what.find("px4:0..47"), std::string::npos) << what;
        }
    }
}

// A Z-up board (MotionCal's boards often are): the sensor's readings are the body's turned by
// roll 180. With the rotation applied before calibration, the six-pose calibration finds the
// accelerometer's errors in body axes.
TEST(BoardRotation, AnUpsideDownSensorCalibratesInBodyAxes) {
    sim::SimulationSpec spec;
    spec.scenario = "six-pose";
    spec.sensor_profile = "raw";
    const auto sim = sim::simulate(spec);
    const BoardRotation z_up = parseBoardRotation("px4:8");
    std::vector<ImuSample> sensor = sim.session.samples;
    for (ImuSample& s : sensor) {  // what the Z-up sensor reads: R^T of the body's readings
        s.acc_mps2 = z_up.sensor_to_body.transpose() * s.acc_mps2;
        s.gyro_radps = z_up.sensor_to_body.transpose() * s.gyro_radps;
        s.mag_uT = z_up.sensor_to_body.transpose() * s.mag_uT;
    }
    std::vector<ImuSample> body;
    for (const ImuSample& s : sensor) body.push_back(z_up.apply(s));
    for (std::size_t k = 0; k < body.size(); ++k)
        ASSERT_TRUE(body[k].acc_mps2.isApprox(sim.session.samples[k].acc_mps2, 1e-12));
    CalibrationRequest request;
    request.accelerometer = true;
    const CalibrationRun run = runCalibration(body, request);
    EXPECT_LT(
        (run.accelerometer->calibration.bias_mps2 - sim.sensor.acc.bias_mps2).cwiseAbs().maxCoeff(),
        1e-3 * kStandardGravity_mps2);
    // Without it, the same samples are a different board: the bias is the body's turned.
    const CalibrationRun unrotated = runCalibration(sensor, request);
    EXPECT_GT((unrotated.accelerometer->calibration.bias_mps2 - sim.sensor.acc.bias_mps2).norm(),
              0.1);
}
