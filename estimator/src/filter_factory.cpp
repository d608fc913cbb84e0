// SPDX-License-Identifier: GPL-3.0-or-later
#include "imuwb/filter_factory.h"

#include <stdexcept>

#include "imuwb/gyro_integrator.h"

namespace imuwb {

std::vector<std::string> filterNames() { return {"paper", "paper-naive", "robust", "gyro"}; }

bool isEkfFilter(const std::string& name) {
    return name == "paper" || name == "paper-naive" || name == "robust";
}

namespace {
std::string knownNames() {
    std::string s;
    for (const auto& n : filterNames()) s += (s.empty() ? "" : ", ") + n;
    return s;
}
}  // namespace

AttitudeEkfConfig defaultEkfConfig(const std::string& name) {
    AttitudeEkfConfig c;
    c.name = name;
    if (name == "paper") return c;
    if (name == "paper-naive") {
        c.kinetic.enabled = false;
        return c;
    }
    if (name == "robust") {
        RobustExtensions& r = c.robust;
        r.mag_heading_only = true;
        r.mag_disturbance_gate = true;
        r.rest_bias_update = true;
        r.gyro_saturation_guard = true;
        r.acc_gate = true;
        return c;
    }
    throw std::invalid_argument("'" + name + "' is not an EKF filter (EKF filters: paper, " +
                                "paper-naive, robust)");
}

std::unique_ptr<AttitudeFilter> makeFilter(const AttitudeEkfConfig& config) {
    return std::make_unique<AttitudeEkf>(config);
}

std::unique_ptr<AttitudeFilter> makeFilter(const std::string& name) {
    if (name == "gyro") return std::make_unique<GyroIntegrator>();
    if (isEkfFilter(name)) return makeFilter(defaultEkfConfig(name));
    throw std::invalid_argument("unknown filter '" + name + "' (known: " + knownNames() + ")");
}

}  // namespace imuwb
