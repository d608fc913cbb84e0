// SPDX-License-Identifier: GPL-3.0-or-later
#include "imuwb/flightlog/ulog.h"

#include <algorithm>
#include <bit>
#include <cstring>
#include <functional>

#include "log_file.h"

namespace imuwb::flightlog {

namespace {

constexpr std::uint8_t kMagic[7] = {'U', 'L', 'o', 'g', 0x01, 0x12, 0x35};
constexpr std::uint8_t kSyncMagic[8] = {0x2F, 0x73, 0x13, 0x20, 0x25, 0x0C, 0xBB, 0x12};
constexpr std::size_t kHeaderSize = 16;

int baseTypeSize(const std::string& t) {
    static const std::pair<const char*, int> sizes[] = {
        {"int8_t", 1},  {"uint8_t", 1},  {"int16_t", 2}, {"uint16_t", 2},
        {"int32_t", 4}, {"uint32_t", 4}, {"int64_t", 8}, {"uint64_t", 8},
        {"float", 4},   {"double", 8},   {"bool", 1},    {"char", 1}};
    for (const auto& [name, size] : sizes)
        if (t == name) return size;
    return 0;
}

std::uint16_t u16(const std::uint8_t* p) { return static_cast<std::uint16_t>(p[0] | p[1] << 8); }
std::uint64_t u64(const std::uint8_t* p) {
    std::uint64_t v = 0;
    for (int i = 0; i < 8; ++i) v |= static_cast<std::uint64_t>(p[i]) << (8 * i);
    return v;
}

double readBase(const std::uint8_t* p, const std::string& t) {
    auto load = [&](auto v) {
        std::memcpy(&v, p, sizeof v);
        return static_cast<double>(v);
    };
    if (t == "float") return load(float{});
    if (t == "double") return load(double{});
    if (t == "int8_t") return load(std::int8_t{});
    if (t == "uint8_t" || t == "bool" || t == "char") return load(std::uint8_t{});
    if (t == "int16_t") return load(std::int16_t{});
    if (t == "uint16_t") return load(std::uint16_t{});
    if (t == "int32_t") return load(std::int32_t{});
    if (t == "uint32_t") return load(std::uint32_t{});
    if (t == "int64_t") return load(std::int64_t{});
    if (t == "uint64_t") return load(std::uint64_t{});
    return 0.0;
}

// "type name" or "type[n] name"; false when malformed.
bool parseField(const std::string& text, UlogField& f) {
    const auto space = text.find(' ');
    if (space == std::string::npos || space == 0 || space + 1 >= text.size()) return false;
    std::string type = text.substr(0, space);
    f.name = text.substr(space + 1);
    f.array_size = 0;
    if (const auto open = type.find('['); open != std::string::npos) {
        const auto close = type.find(']', open);
        if (close == std::string::npos || close != type.size() - 1) return false;
        try {
            f.array_size = std::stoi(type.substr(open + 1, close - open - 1));
        } catch (const std::exception&) {
            return false;
        }
        if (f.array_size <= 0 || f.array_size > 65535) return false;
        type = type.substr(0, open);
    }
    f.type = type;
    return true;
}

// "type name" key and the value as text (for info and parameters).
std::pair<std::string, std::string> typedKey(const std::string& key) {
    const auto space = key.find(' ');
    if (space == std::string::npos) return {"", key};
    return {key.substr(0, space), key.substr(space + 1)};
}

std::string valueText(const std::string& type, const std::uint8_t* p, std::size_t n) {
    if (type.rfind("char[", 0) == 0) return std::string(reinterpret_cast<const char*>(p), n);
    const int size = baseTypeSize(type);
    if (size > 0 && static_cast<std::size_t>(size) <= n) {
        const double v = readBase(p, type);
        char buf[40];
        std::snprintf(buf, sizeof buf, "%.10g", v);
        return buf;
    }
    std::string hex;
    for (std::size_t i = 0; i < n && i < 32; ++i) {
        char b[4];
        std::snprintf(b, sizeof b, "%02x", p[i]);
        hex += b;
    }
    return hex;
}

class Parser {
  public:
    explicit Parser(UlogLog& log) : log_(log), b_(log.bytes) {}

    void run() {
        std::size_t at = kHeaderSize;
        std::size_t appended = 0;
        while (at < b_.size()) {
            if (b_.size() - at < 3) {
                problem(at, "truncated message header (" + std::to_string(b_.size() - at) +
                                " bytes left)");
                break;
            }
            const std::size_t size = u16(&b_[at]);
            const char type = static_cast<char>(b_[at + 2]);
            const std::size_t payload = at + 3;
            if (payload + size > b_.size()) {
                problem(at, std::string("message '") + printable(type) + "' of " +
                                std::to_string(size) + " bytes runs past the end of the file");
                at = resync(at + 1, appended);
                continue;
            }
            if (!message(type, payload, size, at)) {
                at = resync(at + 1, appended);
                continue;
            }
            at = payload + size;
            if (type == 'B' && !log_.appended_offsets.empty() && log_.appended_offsets[0] > 0)
                appended = static_cast<std::size_t>(log_.appended_offsets[0]);
        }
    }

  private:
    static char printable(char c) { return c >= 32 && c < 127 ? c : '?'; }

    void problem(std::size_t offset, std::string what) {
        if (log_.problems.size() < 1000) log_.problems.push_back({offset, std::move(what)});
    }

    // The next sync magic (the logger writes them so a reader can find its place again), or
    // the appended data, whichever comes first after `from`; the end when neither.
    std::size_t resync(std::size_t from, std::size_t appended) {
        const auto it = std::search(b_.begin() + static_cast<std::ptrdiff_t>(from), b_.end(),
                                    std::begin(kSyncMagic), std::end(kSyncMagic));
        std::size_t next =
            it == b_.end() ? b_.size() : static_cast<std::size_t>(it - b_.begin()) - 3;
        if (appended > from && appended < next) next = appended;
        if (next < from) next = it == b_.end() ? b_.size() : next + 11;
        return next;
    }

    // One message; false when it is damaged.
    bool message(char type, std::size_t p, std::size_t n, std::size_t at) {
        const std::uint8_t* d = b_.data() + p;
        switch (type) {
            case 'B':
                if (n < 40) return bad(at, "flag bits message shorter than 40 bytes");
                log_.compat_flags.assign(d, d + 8);
                log_.incompat_flags.assign(d + 8, d + 16);
                log_.appended_offsets = {u64(d + 16), u64(d + 24), u64(d + 32)};
                for (int i = 0; i < 8; ++i)
                    if (log_.incompat_flags[static_cast<std::size_t>(i)] & (i == 0 ? 0xFE : 0xFF))
                        problem(at, "unknown incompatible flag bits: the log may not read right");
                return true;
            case 'F':
                return format(std::string(reinterpret_cast<const char*>(d), n), at);
            case 'I':
            case 'P':
            case 'M':
            case 'Q': {
                const std::size_t skip = type == 'M' || type == 'Q' ? 1 : 0;
                if (n < skip + 1 || d[skip] > n - skip - 1)
                    return bad(at, std::string("'") + type + "' message with a bad key length");
                const std::size_t key_len = d[skip];
                const auto [t, key] =
                    typedKey(std::string(reinterpret_cast<const char*>(d + skip + 1), key_len));
                const std::uint8_t* v = d + skip + 1 + key_len;
                const std::size_t vn = n - skip - 1 - key_len;
                const std::string text = valueText(t, v, vn);
                if (type == 'I') log_.info[key] = text;
                if (type == 'M') {
                    auto& values = log_.multi_info[key];
                    if (d[0] && !values.empty())
                        values.back() += text;  // is_continued
                    else
                        values.push_back(text);
                }
                if (type == 'P' || type == 'Q') {
                    const int size = baseTypeSize(t);
                    if (size == 0 || static_cast<std::size_t>(size) > vn)
                        return bad(at, "parameter '" + key + "' of type '" + t + "'");
                    (type == 'P' ? log_.parameters : log_.default_parameters)[key] = readBase(v, t);
                    if (t.find("int") != std::string::npos) log_.integer_parameters.insert(key);
                }
                return true;
            }
            case 'A': {
                if (n < 4) return bad(at, "subscription shorter than 4 bytes");
                UlogSubscription s;
                s.multi_id = d[0];
                s.msg_id = u16(d + 1);
                s.name.assign(reinterpret_cast<const char*>(d + 3), n - 3);
                const auto it = log_.formats.find(s.name);
                if (it == log_.formats.end() || !resolve(it->second))
                    return bad(at, "subscription to '" + s.name + "' which has no usable format");
                s.format = &it->second;
                log_.subscriptions[s.msg_id] = std::move(s);
                return true;
            }
            case 'R':
                return true;
            case 'D': {
                if (n < 2) return bad(at, "data message shorter than 2 bytes");
                const auto it = log_.subscriptions.find(u16(d));
                if (it == log_.subscriptions.end())
                    return bad(at, "data for message id " + std::to_string(u16(d)) +
                                       " with no subscription");
                if (n - 2 < static_cast<std::size_t>(it->second.format->min_size))
                    return bad(at, "data for '" + it->second.name + "' shorter than its format");
                it->second.data.push_back(p + 2);
                last_data_us_ = n >= 10 ? u64(d + 2) : last_data_us_;
                return true;
            }
            case 'L':
            case 'C': {
                const std::size_t head = type == 'L' ? 9 : 11;
                if (n < head) return bad(at, "logged string shorter than its header");
                UlogString s;
                s.level = d[0];
                if (type == 'C') s.tag = u16(d + 1);
                s.timestamp_us = u64(d + (type == 'L' ? 1 : 3));
                s.text.assign(reinterpret_cast<const char*>(d + head), n - head);
                log_.strings.push_back(std::move(s));
                return true;
            }
            case 'S':
                if (n < 8 || !std::equal(d, d + 8, kSyncMagic)) return bad(at, "bad sync magic");
                ++log_.syncs;
                return true;
            case 'O':
                if (n < 2) return bad(at, "dropout shorter than 2 bytes");
                log_.dropouts.emplace_back(last_data_us_, u16(d));
                return true;
            default:
                ++log_.unknown_messages;  // a type this reader does not know: skipped by size
                if (type < 'A' || type > 'Z')
                    return bad(at, std::string("message type 0x") + hex(type) + " is not a letter");
                return true;
        }
    }

    static std::string hex(char c) {
        char b[4];
        std::snprintf(b, sizeof b, "%02x", static_cast<unsigned char>(c));
        return b;
    }

    bool bad(std::size_t at, std::string what) {
        problem(at, std::move(what));
        return false;
    }

    bool format(const std::string& text, std::size_t at) {
        const auto colon = text.find(':');
        if (colon == std::string::npos || colon == 0) return bad(at, "format without a name");
        UlogFormat f;
        f.name = text.substr(0, colon);
        std::size_t start = colon + 1;
        while (start < text.size()) {
            const auto semi = text.find(';', start);
            const std::string part =
                text.substr(start, semi == std::string::npos ? std::string::npos : semi - start);
            if (!part.empty()) {
                UlogField field;
                if (!parseField(part, field))
                    return bad(at, "format '" + f.name + "': field '" + part + "' does not parse");
                f.fields.push_back(field);
            }
            if (semi == std::string::npos) break;
            start = semi + 1;
        }
        f.size = -1;
        log_.formats[f.name] = std::move(f);
        return true;
    }

    // Offsets and sizes, nested formats included; false for an unknown type or a cycle.
    bool resolve(UlogFormat& f, int depth = 0) {
        if (f.size >= 0) return true;
        if (depth > 16) return false;
        int offset = 0;
        for (UlogField& field : f.fields) {
            int size = baseTypeSize(field.type);
            if (size == 0) {
                const auto it = log_.formats.find(field.type);
                if (it == log_.formats.end() || !resolve(it->second, depth + 1)) return false;
                size = it->second.size;
            }
            field.offset = offset;
            field.element_size = size;
            offset += size * std::max(1, field.array_size);
        }
        f.size = offset;
        f.min_size = offset;
        for (auto it = f.fields.rbegin(); it != f.fields.rend(); ++it) {
            if (it->name.rfind("_padding", 0) != 0) break;
            f.min_size = it->offset;
        }
        return true;
    }

    UlogLog& log_;
    const std::vector<std::uint8_t>& b_;
    std::uint64_t last_data_us_ = 0;
};

}  // namespace

std::vector<const UlogSubscription*> UlogLog::topic(const std::string& name) const {
    std::vector<const UlogSubscription*> out;
    for (const auto& [id, s] : subscriptions)
        if (s.name == name) out.push_back(&s);
    std::sort(out.begin(), out.end(),
              [](const auto* a, const auto* b) { return a->multi_id < b->multi_id; });
    return out;
}

std::optional<UlogFieldRef> UlogLog::field(const UlogFormat& format,
                                           const std::string& path) const {
    const UlogFormat* f = &format;
    int offset = 0;
    std::size_t start = 0;
    while (true) {
        const auto dot = path.find('.', start);
        std::string part =
            path.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
        int index = -1;
        if (const auto open = part.find('['); open != std::string::npos) {
            try {
                index = std::stoi(part.substr(open + 1));
            } catch (const std::exception&) {
                return std::nullopt;
            }
            part = part.substr(0, open);
        }
        const auto it = std::find_if(f->fields.begin(), f->fields.end(),
                                     [&](const UlogField& x) { return x.name == part; });
        if (it == f->fields.end()) return std::nullopt;
        if (index >= 0 && index >= std::max(1, it->array_size)) return std::nullopt;
        offset += it->offset + std::max(0, index) * it->element_size;
        if (dot == std::string::npos) {
            if (baseTypeSize(it->type) == 0) return std::nullopt;
            return UlogFieldRef{it->type, offset};
        }
        const auto nested = formats.find(it->type);
        if (nested == formats.end()) return std::nullopt;
        f = &nested->second;
        start = dot + 1;
    }
}

double UlogLog::value(std::size_t payload_offset, const UlogFieldRef& ref) const {
    return readBase(bytes.data() + payload_offset + static_cast<std::size_t>(ref.offset),
                    ref.base_type);
}

std::uint64_t UlogLog::timestamp(std::size_t payload_offset) const {
    return u64(bytes.data() + payload_offset);
}

UlogLog parseUlog(std::vector<std::uint8_t> bytes) {
    UlogLog log;
    log.bytes = std::move(bytes);
    if (log.bytes.size() < kHeaderSize || !std::equal(kMagic, kMagic + 7, log.bytes.begin()))
        throw UlogError("not a ULog file (no \"ULog\" header)");
    log.version = log.bytes[7];
    log.start_us = u64(log.bytes.data() + 8);
    Parser(log).run();
    return log;
}

UlogLog readUlog(const std::string& path) {
    std::vector<std::uint8_t> bytes = readLogBytes<UlogError>(path);
    try {
        return parseUlog(std::move(bytes));
    } catch (const UlogError& e) {
        throw UlogError(path + ": " + e.what());
    }
}

}  // namespace imuwb::flightlog
