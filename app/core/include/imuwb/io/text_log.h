// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Another tool's text log as a session: lines of numbers (commas, tabs or spaces), such as an
// Arduino sketch's serial output saved to a file, a logger's CSV or a plotting tool's export.
// Read through the ascii decoder (app/protocol/src/ascii_decoder.h), the same one a live port
// uses, so a file and a stream of the same lines give the same samples: its columns come from
// a header of names (`columns` "auto", e.g. time_ms,ax_g,...,mz_uT) or a column mapping
// ("t=0@ms;acc=1,2,3@g;gyro=4,5,6@deg/s;mag=7,8,9@uT"). Lines that are not samples are counted,
// not fatal; readings beyond any sensor's range are dropped (imu_sample.h).

#include <cstdint>
#include <optional>
#include <string>

#include "imuwb/imu_sample.h"

namespace imuwb::io {

struct TextLog {
    Session session;
    std::string layout;                // what the decoder read the columns as
    std::uint64_t lines_rejected = 0;  // not samples: a header it did not read, a cut line
    std::uint64_t samples_flagged = 0;
};

// `rate_hz`: the rate of a log without a time column (its samples are then 1/rate apart);
// refused beside a time column. Throws std::invalid_argument for a wrong mapping or a rate
// beside a time column (a usage error), std::runtime_error naming the file for a log of which
// no line is a sample, one without a time column and no rate, or times that do not increase.
TextLog readTextLog(const std::string& path, const std::string& columns,
                    std::optional<double> rate_hz);

}  // namespace imuwb::io
