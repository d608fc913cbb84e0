// SPDX-License-Identifier: GPL-3.0-or-later
#include "imuwb/io/text_log.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <stdexcept>

#include "imuwb/io/atomic_file.h"
#include "imuwb/io/session_csv.h"
#include "imuwb/protocol/decoder.h"

namespace imuwb::io {

TextLog readTextLog(const std::string& path, const std::string& columns,
                    std::optional<double> rate_hz) {
    protocol::DecoderOptions options;
    options.ascii_columns = columns == "auto" ? "" : columns;
    options.ascii_max_line = 1 << 16;
    const auto decoder = protocol::makeDecoder("ascii", options);  // a wrong mapping throws
    std::string text = readWholeFile(path);
    // The last line counts without its end too (a stream's decoder waits for the end).
    if (!text.empty() && text.back() != '\n' && text.back() != '\r') text += '\n';
    protocol::DecodedBatch batch;
    decoder->feed(std::span(reinterpret_cast<const std::uint8_t*>(text.data()), text.size()),
                  batch);
    decoder->finish(batch);
    const protocol::DecoderStats& stats = decoder->stats();

    TextLog log;
    log.layout = decoder->describe();
    log.lines_rejected = stats.rejected();
    log.samples_flagged = stats.samples_flagged;
    if (batch.samples.empty())
        throw std::runtime_error(path + ": no line reads as a sample (" +
                                 std::to_string(stats.rejected()) +
                                 " lines rejected; the columns are " +
                                 (columns == "auto" ? "from a header of names, or 9 or 10 numbers"
                                                    : "'" + columns + "'") +
                                 ")");
    const bool clocked = std::isfinite(batch.samples.front().sample.t_s);
    if (clocked && rate_hz)
        throw std::invalid_argument(
            "--rate is for a log without a time column, and this one has one");
    if (!clocked && !rate_hz)
        throw std::runtime_error(path +
                                 ": no time column: give --rate HZ, the rate it was logged at");
    Session& s = log.session;
    s.samples.reserve(batch.samples.size());
    for (std::size_t i = 0; i < batch.samples.size(); ++i) {
        ImuSample smp = batch.samples[i].sample;
        if (!clocked) smp.t_s = static_cast<double>(i) / *rate_hz;
        if (!s.samples.empty() && !(smp.t_s > s.samples.back().t_s))
            throw std::runtime_error(path + ": sample " + std::to_string(i + 1) + " at " +
                                     messageNumber(smp.t_s) +
                                     " s does not come after the one before (" +
                                     messageNumber(s.samples.back().t_s) + " s)");
        s.samples.push_back(smp);
    }
    s.setMetadata("source", "text log " + std::filesystem::path(path).filename().string() +
                                (log.layout.empty() ? "" : " (" + log.layout + ")"));
    if (rate_hz) s.setMetadata("rate_hz", messageNumber(*rate_hz));
    return log;
}

}  // namespace imuwb::io
