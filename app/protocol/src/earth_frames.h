// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// The earth frames reference devices send their attitude in, other than NED and ENU
// (frames.h has those and the conventions).

#include "imuwb/frames.h"

namespace imuwb::protocol {

// Body to NED from body to NWU (x north, y west, z up): NWU is NED turned 180 deg about north,
// so q_NED = (0, 1, 0, 0) q_NWU; the body axes stay what they are.
inline Quat nwuToNed(const Quat& body_to_nwu) {
    return (Quat(0.0, 1.0, 0.0, 0.0) * body_to_nwu).normalized();
}

}  // namespace imuwb::protocol
