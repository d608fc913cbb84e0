// SPDX-License-Identifier: GPL-3.0-or-later
#include "imuwb/io/text_log.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <stdexcept>

#include "imuwb/io/atomic_file.h"
#include "imuwb/protocol/decoder.h"

namespace imuwb::io {

namespace {

std::string seconds(double t_s) {
    char text[32];
    std::snprintf(text, sizeof text, "%.9g s", t_s);
    return text;
}

}  // namespace

TextLog readTextLog(const std::string& path, const std::string& columns,
                    std::optional<double> rate_hz) {
    protocol::DecoderOptions options;
    options.ascii_columns = columns == "auto" ? "" : columns;
    const auto decoder = protocol::makeDecoder("ascii", options);  // a wrong mapping throws
    const std::string text = readWholeFile(path);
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
                                     seconds(smp.t_s) + " does not come after the one before (" +
                                     seconds(s.samples.back().t_s) + ")");
        s.samples.push_back(smp);
    }
    s.setMetadata("source", "text log " + std::filesystem::path(path).filename().string() +
                                (log.layout.empty() ? "" : " (" + log.layout + ")"));
    if (rate_hz) {
        char rate[32];
        std::snprintf(rate, sizeof rate, "%.9g", *rate_hz);
        s.setMetadata("rate_hz", rate);
    }
    return log;
}

}  // namespace imuwb::io
