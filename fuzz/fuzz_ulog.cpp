// SPDX-License-Identifier: GPL-3.0-or-later
// libFuzzer target for the PX4 ULog reader (ulog.h) and its session (flight_log_session.h):
// arbitrary bytes give a log or a UlogError, a log gives a session or a UlogError; never a
// crash, a hang, a leak or a sanitizer report, and every sample of a session is finite.
#include <cstdint>
#include <cstdlib>
#include <vector>

#include "imuwb/flightlog/flight_log_session.h"
#include "imuwb/flightlog/ulog.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    using namespace imuwb::flightlog;
    try {
        const UlogLog log = parseUlog(std::vector<std::uint8_t>(data, data + size));
        const imuwb::Session s = ulogSession(log);
        for (const auto& smp : s.samples)
            if (!smp.acc_mps2.allFinite() || !smp.gyro_radps.allFinite()) std::abort();
    } catch (const UlogError&) {
    }
    return 0;
}
