// SPDX-License-Identifier: GPL-3.0-or-later
#include "ximu3_decoder.h"

#include <cctype>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <stdexcept>

#include "earth_frames.h"
#include "imuwb/protocol/mavlink.h"
#include "line_splitter.h"

namespace imuwb::protocol {

namespace {

constexpr std::uint8_t kEnd = 0x0A, kEsc = 0xDB, kEscEnd = 0xDC, kEscEsc = 0xDD;
constexpr std::uint8_t kBinaryIdOffset = 0x80;
constexpr std::size_t kTimestampBytes = 8;
constexpr double kSecondsPerTick = 1e-6;
// A quaternion sent with four decimals is within 2e-4 of unit length; a damaged one is not
// within this.
constexpr double kUnitTolerance = 0.01;

// The arguments each data message this decoder reads carries (after the timestamp).
std::optional<std::size_t> argumentCount(char id) {
    switch (id) {
        case 'I':
            return 6;
        case 'M':
            return 3;
        case 'Q':
            return 4;
        case 'L':  // linear acceleration: the quaternion, then the acceleration
        case 'E':  // earth acceleration: likewise
            return 7;
        case 'T':
            return 1;
        default:
            return std::nullopt;
    }
}

bool isDataId(std::uint8_t b) { return b >= 'A' && b <= 'Z'; }

// Undoes the byte stuffing in place; false for an ESC not followed by ESC_END or ESC_ESC.
bool unstuff(std::vector<std::uint8_t>& bytes) {
    std::size_t to = 0;
    for (std::size_t from = 0; from < bytes.size(); ++from, ++to) {
        std::uint8_t b = bytes[from];
        if (b == kEsc) {
            if (++from == bytes.size()) return false;
            if (bytes[from] == kEscEnd)
                b = kEnd;
            else if (bytes[from] == kEscEsc)
                b = kEsc;
            else
                return false;
        }
        bytes[to] = b;
    }
    bytes.resize(to);
    return true;
}

Quat toNed(const Quat& q, Ximu3Earth earth) {
    switch (earth) {
        case Ximu3Earth::Enu:
            return enuToNed(q);
        case Ximu3Earth::Ned:
            return q;
        case Ximu3Earth::Nwu:
            break;
    }
    return nwuToNed(q);
}

// The value of "key":"..." in a flat JSON text, when it is a string of the identity's
// characters (decoder.h); nullopt otherwise.
std::optional<std::string> stringField(const std::string& json, const std::string& key) {
    const std::string needle = "\"" + key + "\":\"";
    const std::size_t at = json.find(needle);
    if (at == std::string::npos) return std::nullopt;
    const std::size_t begin = at + needle.size(), end = json.find('"', begin);
    if (end == std::string::npos || end == begin) return std::nullopt;
    std::string value = json.substr(begin, end - begin);
    for (const char c : value)
        if (!std::isalnum(static_cast<unsigned char>(c)) && c != '.' && c != '_' && c != '-')
            return std::nullopt;
    return value;
}

}  // namespace

std::optional<Ximu3Earth> ximu3EarthFromName(const std::string& name) {
    if (name.empty() || name == "nwu") return Ximu3Earth::Nwu;
    if (name == "enu") return Ximu3Earth::Enu;
    if (name == "ned") return Ximu3Earth::Ned;
    return std::nullopt;
}

Ximu3Decoder::Ximu3Decoder(const std::string& earth)
    : temperature_C_(std::numeric_limits<double>::quiet_NaN()) {
    const auto e = ximu3EarthFromName(earth);
    if (!e)
        throw std::invalid_argument("--ximu3-earth '" + earth +
                                    "' is not one of nwu (the device's default), enu, ned");
    earth_ = *e;
}

void Ximu3Decoder::feed(std::span<const std::uint8_t> bytes, DecodedBatch& out) {
    for (const std::uint8_t b : bytes) {
        if (b == kEnd) {
            if (!overflowed_ && !message_.empty()) message(message_, out);
            overflowed_ = false;
            message_.clear();
            continue;
        }
        if (overflowed_) {
            ++stats_.garbage_bytes;
            continue;
        }
        message_.push_back(b);
        if (message_.size() > kMaxMessage) {
            stats_.garbage_bytes += message_.size();
            message_.clear();
            overflowed_ = true;
        }
    }
}

void Ximu3Decoder::finish(DecodedBatch& out) {
    release(out);
    if (pending_reference_) alone(*pending_reference_, out);
    pending_reference_.reset();
}

void Ximu3Decoder::alone(const ReferenceAttitude& r, DecodedBatch& out) {
    ++stats_.references_alone;
    out.references.push_back(r);
}

bool Ximu3Decoder::sameInstant(double a_s, double b_s) const {
    return a_s == b_s || std::abs(a_s - b_s) < 0.5 * last_step_s_;
}

void Ximu3Decoder::message(std::vector<std::uint8_t>& bytes, DecodedBatch& out) {
    const std::uint8_t first = bytes.front();
    if (first == '{') {
        std::string json(bytes.begin(), bytes.end());
        if (!json.empty() && json.back() == '\r') json.pop_back();
        commandMessage(json, out);
        return;
    }
    if (first >= kBinaryIdOffset && isDataId(first - kBinaryIdOffset)) {
        const char id = static_cast<char>(first - kBinaryIdOffset);
        const auto count = argumentCount(id);
        if (!count) {
            if (id == 'N' || id == 'F') {
                if (!unstuff(bytes) || bytes.size() < 1 + kTimestampBytes) {
                    ++stats_.frames_bad_length;
                    return;
                }
                ++binary_messages_;
                std::string text(bytes.begin() + 1 + kTimestampBytes, bytes.end());
                while (!text.empty() && text.back() == '\0') text.pop_back();
                textMessage(id == 'N' ? "notification" : "error", text, out);
            } else {
                ++other_messages_;
            }
            return;
        }
        if (!unstuff(bytes) || bytes.size() != 1 + kTimestampBytes + 4 * *count) {
            malformed(id);
            return;
        }
        // Little-endian, as MAVLink's fields are.
        const std::uint64_t timestamp = mavlink::getU64(bytes, 1);
        double args[7];
        for (std::size_t k = 0; k < *count; ++k)
            args[k] = mavlink::getF32(bytes, 1 + kTimestampBytes + 4 * k);
        ++binary_messages_;
        dataMessage(id, timestamp, args, *count, out);
        return;
    }
    std::string text(bytes.begin(), bytes.end());
    if (text.back() == '\r') text.pop_back();
    if (text.size() < 3 || !isDataId(static_cast<std::uint8_t>(text[0])) || text[1] != ',') {
        stats_.garbage_bytes += bytes.size() + 1;  // with its LF
        return;
    }
    const char id = text[0];
    const auto count = argumentCount(id);
    const std::size_t comma = text.find(',', 2);
    const std::string stamp = text.substr(2, comma == std::string::npos ? comma : comma - 2);
    char* end = nullptr;
    const unsigned long long timestamp = std::strtoull(stamp.c_str(), &end, 10);
    const bool stamp_ok =
        !stamp.empty() && *end == '\0' && std::isdigit(static_cast<unsigned char>(stamp[0]));
    if (!count) {
        if ((id == 'N' || id == 'F') && stamp_ok && comma != std::string::npos) {
            ++ascii_messages_;
            textMessage(id == 'N' ? "notification" : "error", text.substr(comma + 1), out);
        } else if (id == 'N' || id == 'F') {
            ++stats_.frames_bad_length;
        } else {
            ++other_messages_;
        }
        return;
    }
    if (!stamp_ok || comma == std::string::npos ||
        !parseNumberFields(std::string_view(text).substr(comma + 1), fields_) ||
        fields_.size() != *count) {
        malformed(id);
        return;
    }
    ++ascii_messages_;
    dataMessage(id, timestamp, fields_.data(), *count, out);
}

void Ximu3Decoder::dataMessage(char id, std::uint64_t timestamp_us, const double* a,
                               std::size_t count, DecodedBatch& out) {
    for (std::size_t k = 0; k < count; ++k) {
        if (!std::isfinite(a[k])) {
            malformed(id);
            return;
        }
    }
    const double t_s = static_cast<double>(timestamp_us) * kSecondsPerTick;
    if (!(t_s <= kMaxAbsTime_s)) {
        malformed(id);
        return;
    }
    switch (id) {
        case 'I': {
            DecodedSample d;
            d.sample.t_s = t_s;
            d.sample.gyro_radps = Vec3(a[0], a[1], a[2]) * kRadPerDeg;
            d.sample.acc_mps2 = Vec3(a[3], a[4], a[5]) * kStandardGravity_mps2;
            d.sample.mag_uT = pending_field_uT_.value_or(Vec3::Zero());
            d.sample.temp_C = temperature_C_;
            pending_field_uT_.reset();  // this sample's, delivered or not
            ++stats_.frames_accepted;
            if (!acceptReadings(d.sample)) return;
            if (held_ && t_s > held_->sample.t_s) last_step_s_ = t_s - held_->sample.t_s;
            release(out);
            // A quaternion that came before this sample, nearer to it than to the one before.
            if (pending_reference_) {
                if (sameInstant(pending_reference_->board_time_s, t_s))
                    d.reference = pending_reference_->attitude;
                else
                    alone(*pending_reference_, out);
                pending_reference_.reset();
            }
            countByClock(t_s);
            // The field arrives at 20 Hz against 400 Hz samples: the check compares each sample
            // with its neighbours, so it sees the last field on every sample, not a field that
            // comes and goes.
            if (d.sample.hasMagnetometerReading()) last_field_uT_ = d.sample.mag_uT;
            ImuSample checked = d.sample;
            checked.mag_uT = last_field_uT_;
            flagImplausible(checked);
            held_ = d;
            return;
        }
        case 'M': {
            const Vec3 field = Vec3(a[0], a[1], a[2]) * kNormalisedFieldUT;
            if (!(field.array().abs() <= kMaxAbsMag_uT).all()) {
                ++stats_.frames_bad_length;
                return;
            }
            ++stats_.frames_accepted;
            pending_field_uT_ = field;
            return;
        }
        case 'T':
            if (!(a[0] >= kMinTemperature_C && a[0] <= kMaxTemperature_C)) {
                ++stats_.frames_bad_length;
                return;
            }
            ++stats_.frames_accepted;
            temperature_C_ = a[0];
            return;
        default: {  // Q, L, E: the quaternion first
            const Quat q(a[0], a[1], a[2], a[3]);
            if (!(std::abs(q.norm() - 1.0) < kUnitTolerance)) {
                ++stats_.frames_bad_length;
                return;
            }
            ++stats_.frames_accepted;
            ++quaternions_;
            const Quat attitude = toNed(q.normalized(), earth_);
            // Q and L (or E) at one rate carry the same quaternion: the first is the sample's,
            // the rest say nothing new.
            if (held_ && sameInstant(held_->sample.t_s, t_s)) {
                if (!held_->reference) held_->reference = attitude;
            } else if (pending_reference_ && pending_reference_->board_time_s == t_s) {
                // The same quaternion again (Q and L ahead of their sample): already waiting.
            } else if (!held_ || t_s > held_->sample.t_s) {
                // Perhaps the next sample's: it waits for that sample's timestamp.
                if (pending_reference_) alone(*pending_reference_, out);
                pending_reference_ = ReferenceAttitude{t_s, attitude};
            } else {
                alone({t_s, attitude}, out);
            }
            return;
        }
    }
}

void Ximu3Decoder::malformed(char id) {
    ++stats_.frames_bad_length;
    // The field before a lost inertial message was that sample's: kept, it would go with the
    // next sample, whose own field may have been lost with this one (a damaged LF joins the two).
    if (id == 'I') pending_field_uT_.reset();
}

void Ximu3Decoder::textMessage(const std::string& kind, const std::string& text,
                               DecodedBatch& out) {
    ++stats_.frames_accepted;
    out.messages.push_back("x-IMU3 " + kind + ": " + text);
}

void Ximu3Decoder::commandMessage(const std::string& json, DecodedBatch& out) {
    // A command message is one JSON object with a quoted key ({"key":value}); anything else
    // that starts with '{' is garbage.
    if (json.size() < 4 || json.compare(0, 2, "{\"") != 0 || json.back() != '}') {
        stats_.garbage_bytes += json.size() + 1;  // with its LF
        return;
    }
    ++stats_.frames_accepted;
    ++command_messages_;
    // A ping response ({"ping":{...,"sn":"..."}}) or the reply to reading the serial number.
    std::optional<std::string> serial = stringField(json, "sn");
    if (!serial) serial = stringField(json, "serial_number");
    constexpr std::size_t kMaxSerial = 64 - 6;  // the identity's 64 characters, "ximu3:" first
    // Only a reply that names the device is passed on: other boards print JSON lines too, and
    // a stream of them alone must not be taken for an x-IMU3 (detectProtocol counts messages).
    if (serial && serial->size() <= kMaxSerial) {
        device_identity_ = "ximu3:" + *serial;
        out.messages.push_back(json);
    }
}

void Ximu3Decoder::release(DecodedBatch& out) {
    if (!held_) return;
    out.samples.push_back(*held_);
    held_.reset();
}

std::string Ximu3Decoder::describe() const {
    static const char* kEarth[] = {"NWU", "ENU", "NED"};
    std::string out;
    if (ascii_messages_ + binary_messages_ > 0) {
        out = std::string("x-IMU3 ") +
              (binary_messages_ == 0  ? "ASCII"
               : ascii_messages_ == 0 ? "binary"
                                      : "ASCII and binary") +
              " messages";
        if (quaternions_)
            out += std::string(", quaternion taken as in ") + kEarth[static_cast<int>(earth_)] +
                   (earth_ == Ximu3Earth::Ned ? "" : " (turned to NED)");
    }
    if (command_messages_)
        out += (out.empty() ? "" : ", ") + std::to_string(command_messages_) + " command messages";
    if (other_messages_)
        out += (out.empty() ? "" : ", ") + std::to_string(other_messages_) +
               " other x-IMU3 messages skipped";
    return out;
}

}  // namespace imuwb::protocol
