// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// A DataFlash log writer for the tests and the fuzzer's seed corpus (dataflash.h): FMT messages
// and messages of the types they define, each value given in its column's unit and scaled and
// rounded as its format character says.

#include <cmath>
#include <cstdint>
#include <cstring>
#include <map>
#include <stdexcept>
#include <string>
#include <utility>
#include <variant>
#include <vector>

namespace imuwb::test {

using Bytes = std::vector<std::uint8_t>;
using Value = std::variant<double, std::string>;

// The size of a format character's field, as pymavlink's DFReader.FORMAT_TO_STRUCT has it
// (written out here, not taken from the reader under test).
inline int fieldSize(char c) {
    switch (c) {
        case 'b':
        case 'B':
        case 'M':
            return 1;
        case 'h':
        case 'H':
        case 'c':
        case 'C':
        case 'g':
            return 2;
        case 'i':
        case 'I':
        case 'f':
        case 'e':
        case 'E':
        case 'L':
        case 'n':
            return 4;
        case 'd':
        case 'q':
        case 'Q':
            return 8;
        case 'N':
            return 16;
        case 'Z':
        case 'a':
            return 64;
        default:
            throw std::invalid_argument(std::string("format character ") + c);
    }
}

// Writes DataFlash as AP_Logger does: FMT messages, then messages of the types they define.
class DataflashWriter {
  public:
    DataflashWriter() = default;
    void fmt(std::uint8_t type, const std::string& name, const std::string& format,
             const std::string& columns) {
        int length = 3;
        for (const char c : format) length += fieldSize(c);
        formats_[name] = {type, format};
        Bytes b = {0xA3, 0x95, 0x80, type, static_cast<std::uint8_t>(length)};
        fixed(b, name, 4);
        fixed(b, format, 16);
        fixed(b, columns, 64);
        bytes_.insert(bytes_.end(), b.begin(), b.end());
    }
    void add(const std::string& name, const std::vector<Value>& values) {
        const auto& [type, format] = formats_.at(name);
        if (values.size() != format.size())
            throw std::invalid_argument(name + ": " + std::to_string(values.size()) +
                                        " values for " + std::to_string(format.size()) + " fields");
        Bytes b = {0xA3, 0x95, type};
        for (std::size_t i = 0; i < format.size(); ++i) put(b, format[i], values[i]);
        bytes_.insert(bytes_.end(), b.begin(), b.end());
    }
    Bytes& bytes() { return bytes_; }

  private:
    static void fixed(Bytes& b, const std::string& s, std::size_t n) {
        for (std::size_t i = 0; i < n; ++i) b.push_back(i < s.size() ? s[i] : 0);
    }
    template <class T>
    static void raw(Bytes& b, T v) {
        std::uint8_t p[sizeof v];
        std::memcpy(p, &v, sizeof v);
        b.insert(b.end(), p, p + sizeof v);
    }
    static void put(Bytes& b, char c, const Value& value) {
        if (c == 'n' || c == 'N' || c == 'Z') {
            fixed(b, std::get<std::string>(value), static_cast<std::size_t>(fieldSize(c)));
            return;
        }
        const double v = std::get<double>(value);
        switch (c) {
            case 'b':
                raw(b, static_cast<std::int8_t>(v));
                break;
            case 'B':
            case 'M':
                raw(b, static_cast<std::uint8_t>(v));
                break;
            case 'h':
                raw(b, static_cast<std::int16_t>(std::lround(v)));
                break;
            case 'H':
                raw(b, static_cast<std::uint16_t>(std::lround(v)));
                break;
            case 'c':
                raw(b, static_cast<std::int16_t>(std::lround(v * 100.0)));
                break;
            case 'C':
                raw(b, static_cast<std::uint16_t>(std::lround(v * 100.0)));
                break;
            case 'i':
                raw(b, static_cast<std::int32_t>(v));
                break;
            case 'I':
                raw(b, static_cast<std::uint32_t>(v));
                break;
            case 'e':
                raw(b, static_cast<std::int32_t>(std::lround(v * 100.0)));
                break;
            case 'E':
                raw(b, static_cast<std::uint32_t>(std::lround(v * 100.0)));
                break;
            case 'L':
                raw(b, static_cast<std::int32_t>(std::lround(v * 1e7)));
                break;
            case 'f':
                raw(b, static_cast<float>(v));
                break;
            case 'd':
                raw(b, v);
                break;
            case 'q':
                raw(b, static_cast<std::int64_t>(v));
                break;
            case 'Q':
                raw(b, static_cast<std::uint64_t>(v));
                break;
            default:
                throw std::invalid_argument(std::string("format character ") + c);
        }
    }
    std::map<std::string, std::pair<std::uint8_t, std::string>> formats_;
    Bytes bytes_;
};

// ArduPilot 4.x's definitions (the LogStructure.h of AP_Logger, AP_InertialSensor, AP_Compass
// and AP_AHRS) of the messages the reader takes, at the type numbers 64..68.
inline const char* const kArduPilotImuColumns =
    "TimeUS,I,GyrX,GyrY,GyrZ,AccX,AccY,AccZ,EG,EA,T,GH,AH,GHz,AHz";
inline void defineArduPilot4(DataflashWriter& w) {
    w.fmt(64, "PARM", "QNff", "TimeUS,Name,Value,Default");
    w.fmt(65, "MSG", "QZ", "TimeUS,Message");
    w.fmt(66, "IMU", "QBffffffIIfBBHH", kArduPilotImuColumns);
    w.fmt(67, "MAG", "QBhhhhhhhhhBI",
          "TimeUS,I,MagX,MagY,MagZ,OfsX,OfsY,OfsZ,MOX,MOY,MOZ,Health,S");
    w.fmt(68, "ATT", "QccccCCCCB",
          "TimeUS,DesRoll,Roll,DesPitch,Pitch,DesYaw,Yaw,ErrRP,ErrYaw,AEKF");
}

}  // namespace imuwb::test
