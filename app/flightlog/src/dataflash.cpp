// SPDX-License-Identifier: GPL-3.0-or-later
#include "imuwb/flightlog/dataflash.h"

#include <algorithm>
#include <cstring>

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
        out.push_back(s.substr(start, comma == std::string::npos ? std::string::npos
                                                                : comma - start));
        if (comma == std::string::npos) return out;
        start = comma + 1;
    }
}

class Parser {
  public:
    explicit Parser(DataflashLog& log) : log_(log) {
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
        while (at + kHeaderSize <= b.size()) {
            const auto it = by_type_.find(b[at + 2]);
            if (b[at] != kHead1 || b[at + 1] != kHead2 || it == by_type_.end()) {
                if (!skipping_from) skipping_from = at;
                ++at;
                ++log_.garbage_bytes;
                continue;
            }
            const DataflashFormat& f = log_.formats[it->second];
            if (at + static_cast<std::size_t>(f.length) > b.size()) break;  // cut off by the end
            if (skipping_from) {
                damaged(*skipping_from, at);
                skipping_from.reset();
            }
            const std::size_t body = at + kHeaderSize;
            const std::size_t index = it->second;
            at += static_cast<std::size_t>(f.length);
            ++whole_;
            if (log_.formats[index].type == kFmtType) {
                readFmt(body);
                continue;
            }
            const DataflashLog::Message m{body, index};
            const DataflashFormat& format = log_.formats[index];
            log_.messages[format.name].push_back(m);
            last_ = &log_.messages[format.name];
            last_end_ = at;
            if (format.name == "PARM") readParameter(m);
            if (format.name == "MSG") {
                const std::string t = log_.text(m, "Message");
                if (!t.empty()) log_.texts.push_back(t);
            }
        }
        // What follows the last whole message: a block's unwritten tail, or a message the
        // logger was writing when the power went.
        const std::size_t last_end = skipping_from ? *skipping_from : at;
        log_.trailing_bytes = b.size() - last_end;
        if (skipping_from) log_.garbage_bytes -= at - *skipping_from;  // counted as skipped
        if (whole_ == 0)
            throw DataflashError("not an ArduPilot DataFlash log (no message with the 0xA3 0x95 "
                                 "header of a defined type)");
    }

  private:
    // Bytes from `from` to `to` are no message. Without a length or a checksum, the message
    // that ends where they begin is the one the damage most likely hit (bytes inserted into
    // it, or it was cut short): it is dropped too.
    void damaged(std::size_t from, std::size_t to) {
        std::string what = std::to_string(to - from) + " bytes that are no message, up to byte " +
                           std::to_string(to);
        if (last_ && last_end_ == from && !last_->empty()) {
            what += "; the " + log_.format(last_->back()).name + " message before them dropped";
            last_->pop_back();
            last_ = nullptr;
        }
        log_.problems.push_back({from, std::move(what)});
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
        int size = kHeaderSize;
        for (const char c : f.format) {
            const int s = dataflashFieldSize(c);
            if (s == 0) {
                problem(body, "FMT of " + f.name + ": format character '" + std::string(1, c) +
                                  "' is not one of DataFlash's; its messages are skipped");
                return;
            }
            f.offsets.push_back(size - kHeaderSize);
            size += s;
        }
        if (size != f.length || f.columns.size() != f.format.size() || f.name.empty()) {
            problem(body, "FMT of " + f.name + " (type " + std::to_string(f.type) +
                              "): length " + std::to_string(f.length) + " for fields of " +
                              std::to_string(size) + " bytes, " +
                              std::to_string(f.columns.size()) + " columns for " +
                              std::to_string(f.format.size()) + " fields; its messages are "
                              "skipped");
            return;
        }
        define(std::move(f));
    }

    void readParameter(const DataflashLog::Message& m) {
        const DataflashFormat& f = log_.format(m);
        const auto value = DataflashLog::field(f, "Value");
        const std::string name = log_.text(m, "Name");
        if (value && !name.empty()) log_.parameters[name] = log_.value(m, *value);
    }

    void define(DataflashFormat f) {
        if (f.offsets.empty()) {
            int at = 0;
            for (const char c : f.format) {
                f.offsets.push_back(at);
                at += dataflashFieldSize(c);
            }
        }
        by_type_[f.type] = log_.formats.size();
        log_.formats.push_back(std::move(f));
    }

    void problem(std::size_t offset, std::string what) {
        log_.problems.push_back({offset, std::move(what)});
    }

    DataflashLog& log_;
    std::map<std::uint8_t, std::size_t> by_type_;  // type -> its current format
    std::size_t whole_ = 0;                         // messages read
    // The list the last data message went to, and where that message ended.
    std::vector<DataflashLog::Message>* last_ = nullptr;
    std::size_t last_end_ = 0;
};

}  // namespace

int dataflashFieldSize(char type) {
    switch (type) {
        case 'b': case 'B': case 'M': return 1;
        case 'h': case 'H': case 'c': case 'C': return 2;
        case 'i': case 'I': case 'f': case 'e': case 'E': case 'L': case 'n': return 4;
        case 'd': case 'q': case 'Q': return 8;
        case 'N': return 16;
        case 'Z': case 'a': return 64;
        default: return 0;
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

double DataflashLog::value(const Message& m, const DataflashFieldRef& ref) const {
    const std::uint8_t* p = bytes.data() + m.body + static_cast<std::size_t>(ref.offset);
    double v = 0.0;
    switch (ref.type) {
        case 'b': v = load<std::int8_t>(p); break;
        case 'B': case 'M': v = load<std::uint8_t>(p); break;
        case 'h': case 'c': v = load<std::int16_t>(p); break;
        case 'H': case 'C': v = load<std::uint16_t>(p); break;
        case 'i': case 'e': case 'L': v = load<std::int32_t>(p); break;
        case 'I': case 'E': v = load<std::uint32_t>(p); break;
        case 'f': v = load<float>(p); break;
        case 'd': v = load<double>(p); break;
        case 'q': v = load<std::int64_t>(p); break;
        case 'Q': v = load<std::uint64_t>(p); break;
        default: break;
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
