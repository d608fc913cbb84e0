// SPDX-License-Identifier: GPL-3.0-or-later
#include "imuwb/protocol/mavlink.h"

#include <bit>
#include <stdexcept>

namespace imuwb::protocol::mavlink {

namespace {

// CRC_EXTRA and lengths from the MAVLink common message set (serial-formats.md's table).
constexpr MessageInfo kMessages[] = {
    {kHeartbeat, 50, 9, 9},    {kScaledImu, 170, 22, 24},          {kRawImu, 144, 26, 29},
    {kAttitude, 39, 28, 28},   {kAttitudeQuaternion, 246, 32, 48}, {kHighresImu, 93, 62, 63},
    {kScaledImu2, 76, 22, 24},
};

}  // namespace

const MessageInfo* messageInfo(std::uint32_t id) {
    for (const MessageInfo& m : kMessages)
        if (m.id == id) return &m;
    return nullptr;
}

std::uint16_t crcMcrf4xx(std::span<const std::uint8_t> bytes, std::uint16_t crc) {
    for (const std::uint8_t b : bytes) {
        std::uint8_t t = static_cast<std::uint8_t>(b ^ (crc & 0xFF));
        t = static_cast<std::uint8_t>(t ^ (t << 4));
        crc = static_cast<std::uint16_t>((crc >> 8) ^ (t << 8) ^ (t << 3) ^ (t >> 4));
    }
    return crc;
}

std::vector<std::uint8_t> encode(const Frame& f) {
    const MessageInfo* info = messageInfo(f.message);
    if (!info)
        throw std::invalid_argument("MAVLink message " + std::to_string(f.message) +
                                    " is not known to this encoder");
    std::vector<std::uint8_t> payload = f.payload;
    const std::size_t full = f.version == 1 ? info->base_length : info->max_length;
    payload.resize(full, 0);
    if (f.version != 1)
        while (payload.size() > 1 && payload.back() == 0) payload.pop_back();
    std::vector<std::uint8_t> out;
    if (f.version == 1) {
        out = {0xFE,        static_cast<std::uint8_t>(payload.size()), f.sequence, f.system,
               f.component, static_cast<std::uint8_t>(f.message)};
    } else {
        out = {0xFD,
               static_cast<std::uint8_t>(payload.size()),
               0,
               0,
               f.sequence,
               f.system,
               f.component,
               static_cast<std::uint8_t>(f.message),
               static_cast<std::uint8_t>(f.message >> 8),
               static_cast<std::uint8_t>(f.message >> 16)};
    }
    out.insert(out.end(), payload.begin(), payload.end());
    std::uint16_t crc = crcMcrf4xx(std::span(out).subspan(1));
    const std::uint8_t extra = info->crc_extra;
    crc = crcMcrf4xx(std::span(&extra, 1), crc);
    out.push_back(static_cast<std::uint8_t>(crc & 0xFF));
    out.push_back(static_cast<std::uint8_t>(crc >> 8));
    return out;
}

void putU16(std::vector<std::uint8_t>& p, std::size_t at, std::uint16_t v) {
    while (p.size() < at + 2) p.push_back(0);  // (resize trips a GCC 12 false warning)
    p[at] = static_cast<std::uint8_t>(v);
    p[at + 1] = static_cast<std::uint8_t>(v >> 8);
}
void putU32(std::vector<std::uint8_t>& p, std::size_t at, std::uint32_t v) {
    putU16(p, at, static_cast<std::uint16_t>(v));
    putU16(p, at + 2, static_cast<std::uint16_t>(v >> 16));
}
void putU64(std::vector<std::uint8_t>& p, std::size_t at, std::uint64_t v) {
    putU32(p, at, static_cast<std::uint32_t>(v));
    putU32(p, at + 4, static_cast<std::uint32_t>(v >> 32));
}
void putI16(std::vector<std::uint8_t>& p, std::size_t at, std::int16_t v) {
    putU16(p, at, static_cast<std::uint16_t>(v));
}
void putF32(std::vector<std::uint8_t>& p, std::size_t at, float v) {
    putU32(p, at, std::bit_cast<std::uint32_t>(v));
}
std::uint16_t getU16(const std::vector<std::uint8_t>& p, std::size_t at) {
    return static_cast<std::uint16_t>(p[at] | p[at + 1] << 8);
}
std::uint32_t getU32(const std::vector<std::uint8_t>& p, std::size_t at) {
    return static_cast<std::uint32_t>(p[at]) | static_cast<std::uint32_t>(p[at + 1]) << 8 |
           static_cast<std::uint32_t>(p[at + 2]) << 16 |
           static_cast<std::uint32_t>(p[at + 3]) << 24;
}
std::uint64_t getU64(const std::vector<std::uint8_t>& p, std::size_t at) {
    return getU32(p, at) | static_cast<std::uint64_t>(getU32(p, at + 4)) << 32;
}
std::int16_t getI16(const std::vector<std::uint8_t>& p, std::size_t at) {
    return static_cast<std::int16_t>(p[at] | p[at + 1] << 8);
}
float getF32(const std::vector<std::uint8_t>& p, std::size_t at) {
    return std::bit_cast<float>(getU32(p, at));
}

}  // namespace imuwb::protocol::mavlink
