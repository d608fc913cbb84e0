// SPDX-License-Identifier: GPL-3.0-or-later
// The one list of formats: a new format is a Decoder in its own file and a line here.
#include "ascii_decoder.h"
#include "imuwb/protocol/decoder.h"
#include "mavlink_decoder.h"
#include "motioncal_decoder.h"
#include "native_decoder.h"
#include "vectornav_decoder.h"
#include "ximu3_decoder.h"
#include "xsens_decoder.h"

namespace imuwb::protocol {

namespace {

struct Format {
    const char* name;
    std::unique_ptr<Decoder> (*make)(const DecoderOptions& options);
};

const Format kFormats[] = {
    {"native",
     [](const DecoderOptions&) -> std::unique_ptr<Decoder> {
         return std::make_unique<NativeDecoder>();
     }},
    {"mavlink",
     [](const DecoderOptions& options) -> std::unique_ptr<Decoder> {
         return std::make_unique<MavlinkDecoder>(options);
     }},
    {"motioncal",
     [](const DecoderOptions& options) -> std::unique_ptr<Decoder> {
         return std::make_unique<MotionCalDecoder>(options.motioncal_variant);
     }},
    {"vectornav",
     [](const DecoderOptions&) -> std::unique_ptr<Decoder> {
         return std::make_unique<VectorNavDecoder>();
     }},
    {"xsens",
     [](const DecoderOptions&) -> std::unique_ptr<Decoder> {
         return std::make_unique<XsensDecoder>();
     }},
    {"ximu3",
     [](const DecoderOptions& options) -> std::unique_ptr<Decoder> {
         return std::make_unique<Ximu3Decoder>(options.ximu3_earth);
     }},
    {"ascii",
     [](const DecoderOptions& options) -> std::unique_ptr<Decoder> {
         return std::make_unique<AsciiDecoder>(options.ascii_columns, options.ascii_max_line);
     }},
};

}  // namespace

std::vector<std::string> decoderNames() {
    std::vector<std::string> names;
    for (const Format& f : kFormats) names.emplace_back(f.name);
    return names;
}

bool isProtocolChoice(const std::string& name) {
    if (name == "auto") return true;
    for (const Format& f : kFormats)
        if (name == f.name) return true;
    return false;
}

std::string protocolChoices() {
    std::string list = "auto";
    for (const Format& f : kFormats) list += std::string(", ") + f.name;
    return list;
}

std::unique_ptr<Decoder> makeDecoder(const std::string& name, const DecoderOptions& options) {
    for (const Format& f : kFormats)
        if (name == f.name) return f.make(options);
    return nullptr;
}

std::unique_ptr<Decoder> makeDecoder(const std::string& name, const std::string& options) {
    DecoderOptions o;
    o.ascii_columns = options;
    return makeDecoder(name, o);
}

std::optional<std::string> detectProtocol(std::span<const std::uint8_t> first_bytes) {
    std::optional<std::string> best;
    std::uint64_t best_frames = 1;  // at least two frames to count as a match
    for (const Format& f : kFormats) {
        const auto decoder = f.make({});
        DecodedBatch batch;
        decoder->feed(first_bytes, batch);
        // Frames that carry something; a text format also "accepts" header lines.
        const std::uint64_t frames = batch.samples.size() + decoder->pending() +
                                     batch.references.size() + batch.messages.size();
        if (frames > best_frames) {
            best_frames = frames;
            best = f.name;
        }
    }
    return best;
}

}  // namespace imuwb::protocol
