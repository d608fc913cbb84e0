// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// A session written as ArduPilot 4 logs it (dataflash_writer.h), for the tests that take a
// `.bin` through the CLI or the GUI: IMU at the session's rate, MAG and ATT on every 20th
// sample, MAG in milligauss, ATT from the truth, with the given parameters.

#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "dataflash_writer.h"
#include "imuwb/frames.h"
#include "imuwb/imu_sample.h"

namespace imuwb::test {

inline Bytes arduPilotLog(const Session& session,
                          const std::vector<std::pair<const char*, double>>& parameters) {
    DataflashWriter w;
    defineArduPilot4(w);
    w.add("MSG", {0.0, std::string("ArduCopter V4.5.7 (2a3dc4b7)")});
    for (const auto& [name, value] : parameters)
        w.add("PARM", {0.0, std::string(name), value, 0.0});
    const double deg = 180.0 / 3.14159265358979323846;
    for (std::size_t k = 0; k < session.samples.size(); ++k) {
        const ImuSample& x = session.samples[k];
        const double us = 1e6 * (8.0 + x.t_s);
        w.add("IMU", {us, 0.0, x.gyro_radps.x(), x.gyro_radps.y(), x.gyro_radps.z(), x.acc_mps2.x(),
                      x.acc_mps2.y(), x.acc_mps2.z(), 0.0, 0.0,
                      x.hasTemperature() ? x.temp_C : 35.0, 1.0, 1.0, 200.0, 200.0});
        if (k % 20 != 0) continue;
        const Vec3 mG = x.mag_uT * 10.0;
        w.add("MAG", {us, 0.0, mG.x(), mG.y(), mG.z(), 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, us});
        const EulerZyx e = eulerFromQuat(session.truth[k]);
        w.add("ATT", {us, 0.0, e.roll_rad * deg, 0.0, e.pitch_rad * deg, 0.0,
                      std::fmod(e.yaw_rad * deg + 360.0, 360.0), 0.0, 0.0, 3.0});
    }
    return w.bytes();
}

}  // namespace imuwb::test
