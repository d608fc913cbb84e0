// SPDX-License-Identifier: GPL-3.0-or-later
// libFuzzer target for the ArduPilot DataFlash reader (dataflash.h) and its session
// (flight_log_session.h): arbitrary bytes give a log or a DataflashError, a log gives a session
// or a DataflashError; never a crash, a hang, a leak or a sanitizer report, and every sample of
// a session is finite.
#include <cstdint>
#include <cstdlib>
#include <vector>

#include "imuwb/flightlog/dataflash.h"
#include "imuwb/flightlog/flight_log_session.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    using namespace imuwb::flightlog;
    try {
        const DataflashLog log = parseDataflash(std::vector<std::uint8_t>(data, data + size));
        const imuwb::Session s = dataflashSession(log);
        for (const auto& smp : s.samples)
            if (!smp.acc_mps2.allFinite() || !smp.gyro_radps.allFinite()) std::abort();
    } catch (const DataflashError&) {
    }
    return 0;
}
