// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// MAVLink v1 and v2 framing (../shared/notes/serial-formats.md; mavlink.io "Serialization"):
//   v1: 0xFE len seq sysid compid msgid(1) payload crc(2)
//   v2: 0xFD len incompat compat seq sysid compid msgid(3, LE) payload crc(2) [signature(13)]
// CRC-16/MCRF4XX over everything after the start byte, then the message's CRC_EXTRA byte. v2
// senders trim trailing zero bytes of the payload; a receiver zero-fills to the full length.
// Only the messages the workbench reads are known (their CRC_EXTRA and lengths); the encoder is
// for the simulated board and for tests (.tlog round trips).

#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string_view>
#include <vector>

namespace imuwb::protocol::mavlink {

enum MessageId : std::uint32_t {
    kHeartbeat = 0,
    kParamValue = 22,
    kScaledImu = 26,
    kRawImu = 27,
    kAttitude = 30,
    kAttitudeQuaternion = 31,
    kHighresImu = 105,
    kScaledImu2 = 116,
    kAutopilotVersion = 148,
};

// HEARTBEAT's autopilot (MAV_AUTOPILOT, common.xml), the ones the workbench tells apart.
enum Autopilot : std::uint8_t {
    kAutopilotGeneric = 0,  // a board's own firmware
    kAutopilotArduPilot = 3,
    kAutopilotPx4 = 12,
};

struct MessageInfo {
    std::uint32_t id;
    std::uint8_t crc_extra;
    std::uint8_t base_length;  // v1 payload
    std::uint8_t max_length;   // with the v2 extension fields
};
// nullptr for a message this build does not know.
const MessageInfo* messageInfo(std::uint32_t id);

// CRC-16/MCRF4XX (X.25 accumulate): poly 0x1021 reflected, init 0xFFFF; check("123456789") =
// 0x6F91.
std::uint16_t crcMcrf4xx(std::span<const std::uint8_t> bytes, std::uint16_t crc = 0xFFFF);

struct Frame {
    int version = 2;
    std::uint8_t sequence = 0, system = 1, component = 1;
    std::uint32_t message = 0;
    std::vector<std::uint8_t> payload;  // zero-filled to the message's max_length when known
};

// Encodes `frame` (v2 trims trailing zeros of the payload); the message must be known.
std::vector<std::uint8_t> encode(const Frame& frame);

// MAVLink 2 signing (mavlink.io "Message Signing"). A signed frame has incompat flag 0x01 and
// 13 more bytes: link id (1), timestamp (6, LE, 10 us units since 2015-01-01 UTC) and the
// signature (6), the first 48 bits of SHA-256(key + every frame byte from the start byte
// through the CRC + link id + timestamp). The key is 32 bytes, shared out of band; ground
// stations make it as SHA-256 of a passphrase.
using SigningKey = std::array<std::uint8_t, 32>;
constexpr std::size_t kSignatureLength = 13;
// A key from its 64 hexadecimal digits; nullopt for anything else.
std::optional<SigningKey> parseSigningKey(std::string_view hex);
// The key ground stations derive from a passphrase: SHA-256 of its bytes.
SigningKey signingKeyFromPassphrase(std::string_view passphrase);
// The 6 signature bytes for `signed_part`: a signed frame's bytes up to its last 6.
std::array<std::uint8_t, 6> signature(const SigningKey& key,
                                      std::span<const std::uint8_t> signed_part);
// An encoded v2 frame signed: the flag set, the CRC redone, the 13 bytes appended.
std::vector<std::uint8_t> sign(std::vector<std::uint8_t> frame, const SigningKey& key,
                               std::uint8_t link_id, std::uint64_t timestamp_10us);

// Little-endian field access for payload builders and readers.
void putU16(std::vector<std::uint8_t>& p, std::size_t at, std::uint16_t v);
void putU32(std::vector<std::uint8_t>& p, std::size_t at, std::uint32_t v);
void putU64(std::vector<std::uint8_t>& p, std::size_t at, std::uint64_t v);
void putI16(std::vector<std::uint8_t>& p, std::size_t at, std::int16_t v);
void putF32(std::vector<std::uint8_t>& p, std::size_t at, float v);
std::uint16_t getU16(const std::vector<std::uint8_t>& p, std::size_t at);
std::uint32_t getU32(const std::vector<std::uint8_t>& p, std::size_t at);
std::uint64_t getU64(const std::vector<std::uint8_t>& p, std::size_t at);
std::int16_t getI16(const std::vector<std::uint8_t>& p, std::size_t at);
float getF32(const std::vector<std::uint8_t>& p, std::size_t at);

}  // namespace imuwb::protocol::mavlink
