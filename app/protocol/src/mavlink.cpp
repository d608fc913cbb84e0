// SPDX-License-Identifier: GPL-3.0-or-later
#include "imuwb/protocol/mavlink.h"

#include <nettle/sha2.h>

#include <bit>
#include <stdexcept>

namespace imuwb::protocol::mavlink {

namespace {

// CRC_EXTRA and lengths from the MAVLink common message set (serial-formats.md's table).
constexpr MessageInfo kMessages[] = {
    {kHeartbeat, 50, 9, 9},    {kScaledImu, 170, 22, 24},          {kRawImu, 144, 26, 29},
    {kAttitude, 39, 28, 28},   {kAttitudeQuaternion, 246, 32, 48}, {kHighresImu, 93, 62, 63},
    {kScaledImu2, 76, 22, 24}, {kAutopilotVersion, 178, 60, 78},   {kParamValue, 220, 25, 25},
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

std::optional<SigningKey> parseSigningKey(std::string_view hex) {
    if (hex.size() != 2 * std::tuple_size_v<SigningKey>) return std::nullopt;
    auto digit = [](char c) -> int {
        if (c >= '0' && c <= '9') return c - '0';
        if (c >= 'a' && c <= 'f') return c - 'a' + 10;
        if (c >= 'A' && c <= 'F') return c - 'A' + 10;
        return -1;
    };
    SigningKey key{};
    for (std::size_t i = 0; i < key.size(); ++i) {
        const int high = digit(hex[2 * i]), low = digit(hex[2 * i + 1]);
        if (high < 0 || low < 0) return std::nullopt;
        key[i] = static_cast<std::uint8_t>(high << 4 | low);
    }
    return key;
}

SigningKey signingKeyFromPassphrase(std::string_view passphrase) {
    sha256_ctx ctx;
    sha256_init(&ctx);
    sha256_update(&ctx, passphrase.size(),
                  reinterpret_cast<const std::uint8_t*>(passphrase.data()));
    SigningKey key{};
    sha256_digest(&ctx, key.size(), key.data());
    return key;
}

std::array<std::uint8_t, 6> signature(const SigningKey& key,
                                      std::span<const std::uint8_t> signed_part) {
    sha256_ctx ctx;
    sha256_init(&ctx);
    sha256_update(&ctx, key.size(), key.data());
    sha256_update(&ctx, signed_part.size(), signed_part.data());
    std::array<std::uint8_t, 6> first48{};
    sha256_digest(&ctx, first48.size(), first48.data());  // nettle truncates to the first bytes
    return first48;
}

std::vector<std::uint8_t> sign(std::vector<std::uint8_t> frame, const SigningKey& key,
                               std::uint8_t link_id, std::uint64_t timestamp_10us) {
    if (frame.size() < 12 || frame[0] != 0xFD || frame.size() != 12u + frame[1])
        throw std::invalid_argument("only a whole unsigned MAVLink 2 frame can be signed");
    const MessageInfo* info = messageInfo(frame[7] | frame[8] << 8 | frame[9] << 16);
    if (!info) throw std::invalid_argument("MAVLink message not known to this encoder");
    frame[2] |= 0x01u;
    frame.resize(frame.size() - 2);
    std::uint16_t crc = crcMcrf4xx(std::span(frame).subspan(1));
    crc = crcMcrf4xx(std::span(&info->crc_extra, 1), crc);
    frame.push_back(static_cast<std::uint8_t>(crc & 0xFF));
    frame.push_back(static_cast<std::uint8_t>(crc >> 8));
    frame.push_back(link_id);
    for (int i = 0; i < 6; ++i)
        frame.push_back(static_cast<std::uint8_t>(timestamp_10us >> (8 * i)));
    const auto s = signature(key, frame);
    frame.insert(frame.end(), s.begin(), s.end());
    return frame;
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
