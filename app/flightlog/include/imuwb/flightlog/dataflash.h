// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// ArduPilot DataFlash logs (.bin, the autopilot's onboard log), read from the format as
// ArduPilot's AP_Logger writes it and pymavlink's DFReader reads it:
//   every message: 0xA3 0x95, a type byte, then the type's fields, little-endian, no padding,
//   no length and no checksum;
//   type 128 (FMT) defines a type: u8 type, u8 length (with the 3 header bytes), char[4] name,
//   char[16] format, char[64] comma-separated column names; FMT's own definition is fixed;
//   format characters and their sizes: b B (1) h H g (2; g a half float) i I f (4) d q Q (8)
//   n (4 chars)
//   N (16) Z (64) a (int16[32]) M (u8 mode) c C (int16 / uint16 x 0.01) e E (int32 / uint32
//   x 0.01) L (int32 x 1e-7, latitude / longitude).
// A message whose header does not line up (damage) is skipped byte by byte to the next header of
// a known type and the place is reported with its offset (the message just before it dropped:
// see Parser::closeSkipped); messages of a type no FMT defines are reported once per type; a
// FMT that does not add up is reported and its messages skipped by its length; a log that ends
// inside a message is reported, a block's blank tail (0xFF or 0x00) is not; at most 1000
// problems are listed. Like ULog's reader (ulog.h), nothing is thrown
// for damage, only for a file that holds no DataFlash message at all.
// The parser is a pure function of the bytes.

#include <cstdint>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "imuwb/flightlog/ulog.h"

namespace imuwb::flightlog {

class DataflashError : public std::runtime_error {
  public:
    using std::runtime_error::runtime_error;
};

struct DataflashFormat {
    std::uint8_t type = 0;
    std::string name;
    int length = 0;      // bytes, the 3 header bytes included
    std::string format;  // one character per column
    std::vector<std::string> columns;
    std::vector<int> offsets;  // of each column in the message, after the header
    // FMTU's (ArduPilot 3.6 on) for this definition: each column's unit and multiplier id.
    std::string unit_ids, multiplier_ids;
};

// One number of a message: where it is, how it is stored and by what it is multiplied.
struct DataflashFieldRef {
    char type = 'f';
    int offset = 0;
    double multiplier = 1.0;
};

struct DataflashLog {
    std::vector<std::uint8_t> bytes;
    // Every format defined, in the order of their FMT messages (a type defined again takes
    // the new definition for the messages after it).
    std::vector<DataflashFormat> formats;
    struct Message {
        std::size_t body = 0;    // file offset of the first field (after the header)
        std::size_t format = 0;  // index into formats
    };
    std::map<std::string, std::vector<Message>> messages;  // by format name, in file order
    std::map<std::string, double> parameters;              // PARM: the last value of each
    std::vector<std::string> texts;                        // MSG
    std::uint64_t garbage_bytes = 0;   // skipped between messages (each run is a problem)
    std::uint64_t trailing_bytes = 0;  // after the last whole message (a block's unwritten tail)
    std::vector<UlogProblem> problems;
    // UNIT and MULT: what the ids of a format's FMTU stand for.
    std::map<char, std::string> unit_labels;
    std::map<char, double> multipliers;

    // What the log states of a column: its unit's label (empty: not stated, or "UNKNOWN") and
    // its multiplier (none: not stated, or not above 0: ArduPilot's "no multiplier" is 0). An
    // FMTU holds for the definition of its type it follows (or, before any, the first); an id the
    // log's UNIT or MULT do not define is ArduPilot's (AP_Logger/LogStructure.h). A c, C, e or E
    // column's multiplier is none: its format already takes the 1/100.
    struct ColumnUnit {
        std::string unit;
        std::optional<double> multiplier;
    };
    ColumnUnit columnUnit(const DataflashFormat& format, const std::string& column) const;

    const DataflashFormat& format(const Message& m) const { return formats[m.format]; }
    // nullopt when the format has no such column or it is not a number.
    static std::optional<DataflashFieldRef> field(const DataflashFormat& format,
                                                  const std::string& column);
    // A format's time column, multiplied into seconds: TimeUS, or TimeMS in older logs.
    static std::optional<DataflashFieldRef> timeField(const DataflashFormat& format);
    double value(const Message& m, const DataflashFieldRef& ref) const;
    std::string text(const Message& m, const std::string& column) const;  // n, N, Z columns
};

// What `info` shows of each message: how many, of how many instances (the `I` column: sensors;
// `C`: EKF cores), and the rate of one instance (the lowest) [Hz] by its own time stamps.
struct DataflashMessageSummary {
    std::string name;
    std::size_t count = 0;
    std::size_t instances = 1;
    double rate_hz = 0.0;
};
std::vector<DataflashMessageSummary> summarise(const DataflashLog& log);

// The size in bytes of a format character's field; 0 for a character that is not one.
int dataflashFieldSize(char type);

// Throws DataflashError only when no message lines up anywhere in the bytes.
DataflashLog parseDataflash(std::vector<std::uint8_t> bytes);
DataflashLog readDataflash(const std::string& path);

}  // namespace imuwb::flightlog
