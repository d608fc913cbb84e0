// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// A profile for the board registry's tests, as the wizard or `calibrate` writes it: magnetometer
// and accelerometer with quality gates that pass; `hard_iron_x_uT` moves its hard iron, so that
// two profiles of a board show a drift.
#include <nlohmann/json.hpp>
#include <string>

#include "imuwb/io/calibration_json.h"

namespace imuwb::test {

inline std::string registryProfileJson(const std::string& board, double hard_iron_x_uT) {
    calib::CalibrationProfile p;
    p.board = board;
    p.created_utc = "2026-12-18T00:00:00Z";
    calib::MagnetometerCalibration mag;
    mag.hard_iron_uT = Vec3(hard_iron_x_uT, -4.0, 7.0);
    mag.hard_iron_sigma_uT = Vec3::Constant(0.1);
    mag.field_norm_uT = 48.0;
    mag.field_norm_sigma_uT = 0.1;
    p.magnetometer = mag;
    calib::AccelerometerCalibration acc;
    acc.bias_mps2 = Vec3(0.05, -0.02, 0.1);
    acc.scale = Vec3(1.01, 0.99, 1.0);
    p.accelerometer = acc;
    nlohmann::ordered_json j = io::calibrationToJson(p);
    j["quality"] = {{"magnetometer", {{"passed", true}}}, {"accelerometer", {{"passed", true}}}};
    return j.dump();
}

}  // namespace imuwb::test
