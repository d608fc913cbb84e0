// SPDX-License-Identifier: GPL-3.0-or-later
#include "imuwb/flightlog/dataflash.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <map>
#include <tuple>

#include "log_file.h"

namespace imuwb::flightlog {

namespace {

constexpr std::uint8_t kHead1 = 0xA3, kHead2 = 0x95;
constexpr std::uint8_t kFmtType = 0x80;
constexpr int kHeaderSize = 3;
// FMT: u8 type, u8 length, char[4] name, char[16] format, char[64] columns.
constexpr int kFmtLength = kHeaderSize + 1 + 1 + 4 + 16 + 64;

template <class T>
double load(const std::uint8_t* p) {
    T v;
    std::memcpy(&v, p, sizeof v);
    return static_cast<double>(v);
}

std::string fixedText(const std::uint8_t* p, std::size_t n) {
    const auto end = std::find(p, p + n, std::uint8_t{0});
    return {p, end};
}

std::vector<std::string> splitColumns(const std::string& s) {
    std::vector<std::string> out;
    if (s.empty()) return out;
    std::size_t start = 0;
    for (;;) {
        const std::size_t comma = s.find(',', start);
        out.push_back(
            s.substr(start, comma == std::string::npos ? std::string::npos : comma - start));
        if (comma == std::string::npos) return out;
        start = comma + 1;
    }
}

class Parser {
  public:
    explicit Parser(DataflashLog& log) : log_(log) {
        by_type_.fill(-1);
        skip_length_.fill(0);
        DataflashFormat fmt;
        fmt.type = kFmtType;
        fmt.name = "FMT";
        fmt.length = kFmtLength;
        fmt.format = "BBnNZ";
        fmt.columns = {"Type", "Length", "Name", "Format", "Columns"};
        define(std::move(fmt));
    }

    void run() {
        const std::vector<std::uint8_t>& b = log_.bytes;
        std::size_t at = 0;
        std::optional<std::size_t> skipping_from;
        bool cut_off = false;  // a message of a known length runs past the end
        while (at + kHeaderSize <= b.size()) {
            const bool header = b[at] == kHead1 && b[at + 1] == kHead2;
            const std::uint8_t type = b[at + 2];
            if (header && by_type_[type] < 0 && skip_length_[type] > 0) {
                // A type whose FMT was refused: its messages are skipped by their length.
                if (at + skip_length_[type] > b.size()) {
                    cut_off = true;
                    break;
                }
                closeSkipped(skipping_from, at);
                at += skip_length_[type];
                continue;
            }
            if (header && by_type_[type] < 0) {
                // A message of a type no FMT defines: its own run of skipped bytes, counted.
                closeSkipped(skipping_from, at);
                undefinedType(type, at);
                skipping_from = at;
            } else if (!header) {
                if (!skipping_from) skipping_from = at;
            }
            if (!header || by_type_[type] < 0) {
                ++at;
                ++log_.garbage_bytes;
                continue;
            }
            const auto index = static_cast<std::size_t>(by_type_[type]);
            const auto length = static_cast<std::size_t>(log_.formats[index].length);
            if (at + length > b.size()) {  // cut off by the end
                cut_off = true;
                break;
            }
            closeSkipped(skipping_from, at);
            const std::size_t body = at + kHeaderSize;
            at += length;
            ++whole_;
            if (type == kFmtType) {
                readFmt(body);
                continue;
            }
            const DataflashLog::Message m{body, index};
            lists_[index]->push_back(m);
            last_ = lists_[index];
            last_end_ = at;
            const std::string& name = log_.formats[index].name;
            if (name == "PARM") readParameter(m);
            if (name == "FMTU" || name == "UNIT" || name == "MULT") readUnits(name, m);
            if (name == "MSG") {
                const std::string t = log_.text(m, "Message");
                if (!t.empty()) log_.texts.push_back(t);
            }
        }
        // What follows the last whole message: a block's unwritten tail (0xFF, or zeros), or
        // the message the logger was writing when the power went, which is damage.
        const std::size_t last_end = skipping_from ? *skipping_from : at;
        log_.trailing_bytes = b.size() - last_end;
        if (skipping_from) log_.garbage_bytes -= at - *skipping_from;  // counted as skipped
        const auto tail = b.begin() + static_cast<std::ptrdiff_t>(last_end);
        const bool blank = std::all_of(tail, b.end(), [](std::uint8_t x) { return x == 0xFF; }) ||
                           std::all_of(tail, b.end(), [](std::uint8_t x) { return x == 0x00; });
        // The last message of a type no FMT defines: said with its type, no sign of a cut.
        const bool undefined_last = skipping_from && b[last_end] == kHead1 &&
                                    b[last_end + 1] == kHead2 && by_type_[b[last_end + 2]] < 0;
        if (cut_off || (!blank && !undefined_last))
            problem(last_end, "the log ends inside a message (" +
                                  std::to_string(log_.trailing_bytes) +
                                  " bytes after the last whole message): it was cut short");
        for (const auto& [type, p] : undefined_) {
            if (p.first >= log_.problems.size()) continue;
            log_.problems[p.first].what = std::to_string(p.second) + " messages of type " +
                                          std::to_string(type) +
                                          ", which no FMT defines, skipped (the first here)";
        }
        if (problems_not_kept_ > 0)
            log_.problems.push_back(
                {b.size(), std::to_string(problems_not_kept_) + " more damaged places not listed"});
        if (whole_ == 0)
            throw DataflashError(
                "not an ArduPilot DataFlash log (no message with the 0xA3 0x95 "
                "header of a defined type)");
    }

  private:
    static constexpr std::size_t kMaxProblems = 1000;

    // Bytes from `from` to `to` are no message. Without a length or a checksum, the message
    // that ends where they begin is the one the damage most likely hit (bytes inserted into
    // it, or it was cut short): it is dropped too. A run that starts with a whole header of a
    // type no FMT defines is that message, and says nothing of the one before.
    void closeSkipped(std::optional<std::size_t>& from, std::size_t to) {
        if (!from) return;
        const std::size_t start = *from;
        from.reset();
        const std::vector<std::uint8_t>& b = log_.bytes;
        if (b[start] == kHead1 && b[start + 1] == kHead2 && by_type_[b[start + 2]] < 0) return;
        std::string what = std::to_string(to - start) + " bytes that are no message, up to byte " +
                           std::to_string(to);
        if (last_ && last_end_ == start && !last_->empty()) {
            what += "; the " + log_.format(last_->back()).name + " message before them dropped";
            last_->pop_back();
            last_ = nullptr;
        }
        problem(start, std::move(what));
    }

    void undefinedType(std::uint8_t type, std::size_t at) {
        auto [it, first] = undefined_.try_emplace(type, log_.problems.size(), 0);
        ++it->second.second;
        if (first) problem(at, "");  // its text once the messages are counted
        if (first && log_.problems.size() == it->second.first) it->second.first = SIZE_MAX;
    }

    void readFmt(std::size_t body) {
        const std::uint8_t* p = log_.bytes.data() + body;
        DataflashFormat f;
        f.type = p[0];
        f.length = p[1];
        f.name = fixedText(p + 2, 4);
        f.format = fixedText(p + 6, 16);
        f.columns = splitColumns(fixedText(p + 22, 64));
        if (f.type == kFmtType) return;  // FMT's own definition is fixed
        const std::string which =
            "FMT of type " + std::to_string(f.type) + (f.name.empty() ? "" : " (" + f.name + ")");
        // Refused, its messages are still skipped by their length, not taken for damage.
        const auto refuse = [&](const std::string& why) {
            problem(body, which + ": " + why + "; its messages are skipped");
            by_type_[f.type] = -1;
            skip_length_[f.type] = f.length >= kHeaderSize ? static_cast<std::size_t>(f.length) : 0;
            units_before_fmt_.erase(f.type);  // it was for this layout, not the next one's
        };
        int size = kHeaderSize;
        for (const char c : f.format) {
            const int s = dataflashFieldSize(c);
            if (s == 0)
                return refuse("format character '" + std::string(1, c) +
                              "' is not one of DataFlash's");
            f.offsets.push_back(size - kHeaderSize);
            size += s;
        }
        if (size != f.length || f.columns.size() != f.format.size() || f.name.empty())
            return refuse("length " + std::to_string(f.length) + " for fields of " +
                          std::to_string(size) + " bytes, " + std::to_string(f.columns.size()) +
                          " columns for " + std::to_string(f.format.size()) + " fields" +
                          (f.name.empty() ? ", no name" : ""));
        define(std::move(f));
    }

    void readParameter(const DataflashLog::Message& m) {
        const DataflashFormat& f = log_.format(m);
        const auto value = DataflashLog::field(f, "Value");
        const std::string name = log_.text(m, "Name");
        if (value && !name.empty()) log_.parameters[name] = log_.value(m, *value);
    }

    void readUnits(const std::string& name, const DataflashLog::Message& m) {
        const DataflashFormat& f = log_.format(m);
        if (name == "FMTU") {
            const auto type = DataflashLog::field(f, "FmtType");
            if (!type) return;
            const double t = log_.value(m, *type);
            if (!(t >= 0.0 && t < 256.0)) return;
            const auto u = static_cast<std::uint8_t>(t);
            std::pair ids{log_.text(m, "UnitIds"), log_.text(m, "MultIds")};
            if (by_type_[u] < 0) {
                units_before_fmt_[u] = std::move(ids);
            } else {
                DataflashFormat& f_of_type = log_.formats[static_cast<std::size_t>(by_type_[u])];
                std::tie(f_of_type.unit_ids, f_of_type.multiplier_ids) = std::move(ids);
            }
            return;
        }
        const auto id = DataflashLog::field(f, "Id");
        if (!id) return;
        const double v = log_.value(m, *id);
        if (!(v >= 1.0 && v < 128.0)) return;  // an ASCII character
        const char c = static_cast<char>(v);
        if (name == "UNIT") {
            log_.unit_labels[c] = log_.text(m, "Label");
        } else if (const auto mult = DataflashLog::field(f, "Mult")) {
            log_.multipliers[c] = log_.value(m, *mult);
        }
    }

    void define(DataflashFormat f) {
        if (f.offsets.empty()) {
            int at = 0;
            for (const char c : f.format) {
                f.offsets.push_back(at);
                at += dataflashFieldSize(c);
            }
        }
        if (const auto early = units_before_fmt_.find(f.type); early != units_before_fmt_.end()) {
            std::tie(f.unit_ids, f.multiplier_ids) = early->second;
            units_before_fmt_.erase(early);
        }
        by_type_[f.type] = static_cast<int>(log_.formats.size());
        skip_length_[f.type] = 0;
        lists_.push_back(&log_.messages[f.name]);  // a map's elements stay where they are
        log_.formats.push_back(std::move(f));
    }

    void problem(std::size_t offset, std::string what) {
        if (log_.problems.size() >= kMaxProblems) {
            ++problems_not_kept_;
            return;
        }
        log_.problems.push_back({offset, std::move(what)});
    }

    DataflashLog& log_;
    std::array<int, 256> by_type_;              // type -> its current format, -1: none
    std::array<std::size_t, 256> skip_length_;  // a refused FMT's length, 0: none
    std::vector<std::vector<DataflashLog::Message>*> lists_;  // per format: its messages
    // Types with messages but no FMT: (index of their problem, messages seen).
    std::map<std::uint8_t, std::pair<std::size_t, std::size_t>> undefined_;
    // FMTU of a type no FMT has defined yet: for its first definition.
    std::map<std::uint8_t, std::pair<std::string, std::string>> units_before_fmt_;
    std::size_t problems_not_kept_ = 0;
    std::size_t whole_ = 0;  // messages read
    // The list the last data message went to, and where that message ended.
    std::vector<DataflashLog::Message>* last_ = nullptr;
    std::size_t last_end_ = 0;
};

float halfToFloat(std::uint16_t h) {
    const int exponent = (h >> 10) & 0x1F;
    const int mantissa = h & 0x3FF;
    const float sign = (h & 0x8000) ? -1.0f : 1.0f;
    if (exponent == 0) return sign * std::ldexp(static_cast<float>(mantissa), -24);
    if (exponent == 31) return mantissa ? NAN : sign * INFINITY;
    return sign * std::ldexp(static_cast<float>(mantissa + 1024), exponent - 25);
}

}  // namespace

int dataflashFieldSize(char type) {
    switch (type) {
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
            return 0;
    }
}

std::optional<DataflashFieldRef> DataflashLog::field(const DataflashFormat& format,
                                                     const std::string& column) {
    const auto it = std::find(format.columns.begin(), format.columns.end(), column);
    if (it == format.columns.end()) return std::nullopt;
    const auto i = static_cast<std::size_t>(it - format.columns.begin());
    const char type = format.format[i];
    if (type == 'n' || type == 'N' || type == 'Z' || type == 'a') return std::nullopt;
    DataflashFieldRef r;
    r.type = type;
    r.offset = format.offsets[i];
    if (type == 'c' || type == 'C' || type == 'e' || type == 'E') r.multiplier = 0.01;
    if (type == 'L') r.multiplier = 1e-7;
    return r;
}

std::optional<DataflashFieldRef> DataflashLog::timeField(const DataflashFormat& format) {
    if (auto us = field(format, "TimeUS")) {
        us->multiplier = 1e-6;
        return us;
    }
    if (auto ms = field(format, "TimeMS")) {
        ms->multiplier = 1e-3;
        return ms;
    }
    return std::nullopt;
}

DataflashLog::ColumnUnit DataflashLog::columnUnit(const DataflashFormat& format,
                                                  const std::string& column) const {
    ColumnUnit out;
    const auto at = std::find(format.columns.begin(), format.columns.end(), column);
    if (at == format.columns.end()) return out;
    const auto i = static_cast<std::size_t>(at - format.columns.begin());
    // ArduPilot's ids for the units and multipliers the sessions read.
    static const std::map<char, std::string> kUnits = {
        {'E', "rad/s"}, {'k', "deg/s"}, {'o', "m/s/s"}, {'G', "Gauss"}, {'d', "deg"}};
    static const std::map<char, double> kMultipliers = {
        {'-', 0.0},  {'?', 1.0},  {'2', 1e2},  {'1', 1e1},  {'0', 1.0},  {'A', 1e-1}, {'B', 1e-2},
        {'C', 1e-3}, {'D', 1e-4}, {'E', 1e-5}, {'F', 1e-6}, {'G', 1e-7}, {'I', 1e-9}};
    const auto lookup = [](const auto& stated, const auto& known, char id) {
        const auto it = stated.find(id);
        if (it != stated.end()) return std::optional(it->second);
        const auto k = known.find(id);
        return k != known.end() ? std::optional(k->second) : std::nullopt;
    };
    if (i < format.unit_ids.size())
        if (const auto unit = lookup(unit_labels, kUnits, format.unit_ids[i]);
            unit && *unit != "UNKNOWN")
            out.unit = *unit;
    const char type = i < format.format.size() ? format.format[i] : 'f';
    const bool scaled_by_format = type == 'c' || type == 'C' || type == 'e' || type == 'E';
    if (i < format.multiplier_ids.size() && !scaled_by_format)
        if (const auto mult = lookup(multipliers, kMultipliers, format.multiplier_ids[i]);
            mult && *mult > 0.0 && std::isfinite(*mult))
            out.multiplier = *mult;
    return out;
}

double DataflashLog::value(const Message& m, const DataflashFieldRef& ref) const {
    const std::size_t at = m.body + static_cast<std::size_t>(ref.offset);
    if (ref.offset < 0 ||
        at + static_cast<std::size_t>(dataflashFieldSize(ref.type)) > bytes.size())
        return NAN;  // a reference into another format's message
    const std::uint8_t* p = bytes.data() + at;
    double v = 0.0;
    switch (ref.type) {
        case 'b':
            v = load<std::int8_t>(p);
            break;
        case 'B':
        case 'M':
            v = load<std::uint8_t>(p);
            break;
        case 'h':
        case 'c':
            v = load<std::int16_t>(p);
            break;
        case 'H':
        case 'C':
            v = load<std::uint16_t>(p);
            break;
        case 'i':
        case 'e':
        case 'L':
            v = load<std::int32_t>(p);
            break;
        case 'I':
        case 'E':
            v = load<std::uint32_t>(p);
            break;
        case 'f':
            v = load<float>(p);
            break;
        case 'g':
            v = halfToFloat(static_cast<std::uint16_t>(load<std::uint16_t>(p)));
            break;
        case 'd':
            v = load<double>(p);
            break;
        case 'q':
            v = load<std::int64_t>(p);
            break;
        case 'Q':
            v = load<std::uint64_t>(p);
            break;
        default:
            break;
    }
    return v * ref.multiplier;
}

std::string DataflashLog::text(const Message& m, const std::string& column) const {
    const DataflashFormat& f = format(m);
    const auto it = std::find(f.columns.begin(), f.columns.end(), column);
    if (it == f.columns.end()) return {};
    const auto i = static_cast<std::size_t>(it - f.columns.begin());
    const int size = dataflashFieldSize(f.format[i]);
    if (f.format[i] != 'n' && f.format[i] != 'N' && f.format[i] != 'Z') return {};
    return fixedText(bytes.data() + m.body + static_cast<std::size_t>(f.offsets[i]),
                     static_cast<std::size_t>(size));
}

std::vector<DataflashMessageSummary> summarise(const DataflashLog& log) {
    std::vector<DataflashMessageSummary> out;
    for (const auto& [name, messages] : log.messages) {
        if (messages.empty()) continue;
        DataflashMessageSummary m;
        m.name = name;
        m.count = messages.size();
        // Per instance: messages, first and last time [s].
        std::map<double, std::tuple<std::size_t, double, double>> instances;
        for (const DataflashLog::Message& x : messages) {
            const DataflashFormat& f = log.format(x);
            auto instance = DataflashLog::field(f, "I");
            if (!instance) instance = DataflashLog::field(f, "C");
            const auto time = DataflashLog::timeField(f);
            double i = instance ? log.value(x, *instance) : 0.0;
            if (!(i >= 0.0 && i < 256.0)) i = -1.0;  // no instance number (NaN: not a key)
            const double t = time ? log.value(x, *time) : NAN;
            auto [it, first] = instances.try_emplace(i, 0, t, t);
            auto& [n, t0, t1] = it->second;
            ++n;
            if (std::isfinite(t)) {
                t0 = std::isfinite(t0) ? std::min(t0, t) : t;
                t1 = std::isfinite(t1) ? std::max(t1, t) : t;
            }
        }
        m.instances = instances.size();
        const auto& [n, t0, t1] = instances.begin()->second;
        if (n > 1 && t1 > t0) m.rate_hz = static_cast<double>(n - 1) / (t1 - t0);
        out.push_back(m);
    }
    return out;
}

DataflashLog parseDataflash(std::vector<std::uint8_t> bytes) {
    DataflashLog log;
    log.bytes = std::move(bytes);
    Parser(log).run();
    return log;
}

DataflashLog readDataflash(const std::string& path) {
    std::vector<std::uint8_t> bytes = readLogBytes<DataflashError>(path);
    try {
        return parseDataflash(std::move(bytes));
    } catch (const DataflashError& e) {
        throw DataflashError(path + ": " + e.what());
    }
}

}  // namespace imuwb::flightlog
