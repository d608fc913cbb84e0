// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// PX4 ULog, read from the format specification (PX4 user guide, "ULog File Format"):
//   header: "ULog" 0x01 0x12 0x35, u8 version, u64 start time [us]
//   messages: u16 payload size, u8 type, payload; types
//     B flag bits (compat[8], incompat[8], appended offsets u64[3]; first message if present)
//     F format "name:type field;type[n] field;..." (nested types by name, arrays)
//     I info / M multi info (continued) / P parameter / Q default parameter: typed key, value
//     A subscription (u8 multi id, u16 msg id, name) / R unsubscription
//     D data (u16 msg id, the format's bytes: first field the u64 timestamp [us])
//     L logged string (u8 level, u64 time, text) / C tagged (u8 level, u16 tag, u64 time, text)
//     S sync (8 magic bytes) / O dropout (u16 duration [ms])
// A message of an unknown type is skipped by its size. Damage (a size past the end, a data
// message for no subscription, a format that does not parse) is reported with its offset and
// the reader searches for the next sync magic; with the DATA_APPENDED flag it also resumes at
// the appended offset. What was valid up to the damage is kept; nothing is thrown for damage,
// only for a file that is not ULog at all.
// Little-endian throughout. The parser is a pure function of the bytes.

#include <cstdint>
#include <map>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

namespace imuwb::flightlog {

class UlogError : public std::runtime_error {
  public:
    using std::runtime_error::runtime_error;
};

struct UlogField {
    std::string type;  // a base type (float, uint64_t, ...) or a nested format's name
    std::string name;
    int array_size = 0;    // 0 for a scalar
    int offset = 0;        // in the message, bytes
    int element_size = 0;  // bytes of one element
};

struct UlogFormat {
    std::string name;
    std::vector<UlogField> fields;
    int size = 0;  // bytes; -1 while nested types are unresolved
    // The logger leaves out padding at the end of a message: data may be this short.
    int min_size = 0;
};

struct UlogSubscription {
    std::uint16_t msg_id = 0;
    std::uint8_t multi_id = 0;
    std::string name;
    const UlogFormat* format = nullptr;
    std::vector<std::size_t> data;  // file offsets of each data message's payload (after msg id)
};

struct UlogString {
    int level = 0;  // '0'..'7' as in syslog
    std::optional<std::uint16_t> tag;
    std::uint64_t timestamp_us = 0;
    std::string text;
};

struct UlogProblem {
    std::size_t offset = 0;
    std::string what;
};

// A resolved path to one number in a message ("q[0]", "accelerometer_m_s2[2]", "x.y[1]").
struct UlogFieldRef {
    std::string base_type;
    int offset = 0;
};

struct UlogLog {
    std::vector<std::uint8_t> bytes;
    int version = 0;
    std::uint64_t start_us = 0;
    std::vector<std::uint8_t> compat_flags, incompat_flags;
    std::vector<std::uint64_t> appended_offsets;
    std::map<std::string, UlogFormat> formats;
    std::map<std::string, std::string> info;  // key name -> value as text
    std::map<std::string, std::vector<std::string>> multi_info;
    std::map<std::string, double> parameters, default_parameters;
    // The parameters whose type the log states as an integer (PX4's int32_t: device ids,
    // priorities); the others are float, whatever their value (CAL_ACC0_XSCALE 1.0 is a float).
    std::set<std::string> integer_parameters;
    std::map<std::uint16_t, UlogSubscription> subscriptions;
    std::vector<UlogString> strings;
    std::vector<std::pair<std::uint64_t, std::uint16_t>> dropouts;  // (time of last data, ms)
    std::size_t syncs = 0, unknown_messages = 0;
    std::vector<UlogProblem> problems;

    // The subscriptions of a topic, by multi id.
    std::vector<const UlogSubscription*> topic(const std::string& name) const;
    // nullopt when the format has no such field (or it is not a number).
    std::optional<UlogFieldRef> field(const UlogFormat& format, const std::string& path) const;
    double value(std::size_t payload_offset, const UlogFieldRef& ref) const;
    std::uint64_t timestamp(std::size_t payload_offset) const;  // the first field
};

// Throws UlogError only when the header is not ULog's.
UlogLog parseUlog(std::vector<std::uint8_t> bytes);
UlogLog readUlog(const std::string& path);

}  // namespace imuwb::flightlog
