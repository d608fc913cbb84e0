// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// The native binary frame (docs/protocol.md, resources/firmware/imuwb_frame.h): COBS, 0x00
// delimited, CRC-16/CCITT-FALSE.

#include "imuwb/protocol/decoder.h"

namespace imuwb::protocol {

class NativeDecoder final : public Decoder {
  public:
    std::string name() const override { return "native"; }
    void feed(std::span<const std::uint8_t> bytes, DecodedBatch& out) override;

  private:
    void frameEnded(DecodedBatch& out);
    std::vector<std::uint8_t> frame_;
    bool overflowed_ = false;
};

}  // namespace imuwb::protocol
