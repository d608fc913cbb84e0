// SPDX-License-Identifier: GPL-3.0-or-later
#include "imuwb/protocol/decoder.h"

namespace imuwb::protocol {

void Decoder::countSequence(std::uint32_t sequence, int bits, std::uint32_t source) {
    const std::uint64_t modulus = std::uint64_t{1} << bits;
    if (const auto it = last_sequence_.find(source); it != last_sequence_.end()) {
        const std::uint64_t step = (sequence + modulus - it->second) % modulus;
        // A step of more than half the range is a restart or reordering, not a gap.
        if (step > 1 && step < modulus / 2) stats_.samples_lost += step - 1;
    }
    last_sequence_[source] = sequence;
}

}  // namespace imuwb::protocol
