// SPDX-License-Identifier: GPL-3.0-or-later
// libFuzzer target for one decoder (IMUWB_FUZZ_FORMAT): arbitrary bytes, fed in two chunks split
// where the first byte says, must never crash, leak or trip a sanitizer, and every sample the
// decoder accepts must be finite and counted.
#include <cstdint>
#include <cstdlib>
#include <span>
#include <string>

#include "imuwb/protocol/decoder.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    if (size == 0) return 0;
    const auto decoder = imuwb::protocol::makeDecoder(IMUWB_FUZZ_FORMAT);
    if (!decoder) std::abort();
    const std::size_t split = data[0] % size;
    imuwb::protocol::DecodedBatch out;
    const std::span bytes(data + 1, size - 1);
    decoder->feed(bytes.first(std::min(split, bytes.size())), out);
    decoder->feed(bytes.subspan(std::min(split, bytes.size())), out);
    decoder->finish(out);
    for (const auto& s : out.samples)
        if (!s.sample.acc_mps2.allFinite() || !s.sample.gyro_radps.allFinite() ||
            !s.sample.mag_uT.allFinite())
            std::abort();
    const auto& st = decoder->stats();
    if (out.samples.size() > st.frames_accepted) std::abort();
    if (st.garbage_bytes > size) std::abort();
    // What the stream says of itself is one line of text the session's metadata can hold.
    for (const std::string& said : {decoder->readingsCorrectedBy(), decoder->deviceIdentity()})
        if (said.find_first_of("\r\n") != std::string::npos) std::abort();
    (void)imuwb::protocol::detectProtocol(bytes);
    return 0;
}
