// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once

#include <stdexcept>

namespace imuwb::calib {

// Degenerate or unusable calibration data: the message says what is missing, and nothing is
// fitted.
class CalibrationRefused : public std::runtime_error {
  public:
    using std::runtime_error::runtime_error;
};

}  // namespace imuwb::calib
