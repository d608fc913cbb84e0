// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// An attitude series put on other times: slerp between the two attitudes around each time;
// missing (frames.h) outside the series' span or where either neighbour is missing.

#include <vector>

#include "imuwb/frames.h"

namespace imuwb {

// `times` ascending, one per attitude.
std::vector<Quat> resampleAttitudes(const std::vector<double>& times,
                                    const std::vector<Quat>& attitudes,
                                    const std::vector<double>& at);

}  // namespace imuwb
