// SPDX-License-Identifier: GPL-3.0-or-later
#include "xsens_decoder.h"

#include <cmath>
#include <cstring>
#include <limits>
#include <numbers>

#include "earth_frames.h"

namespace imuwb::protocol {

namespace {
constexpr std::uint8_t kPreamble = 0xFA, kBusMaster = 0xFF, kMtData2 = 0x36;
constexpr std::size_t kMaxPayload = 2048;  // MTData2 of every output fits well under this

std::uint32_t be(std::span<const std::uint8_t> p, std::size_t at, int bytes) {
    std::uint32_t v = 0;
    for (int i = 0; i < bytes; ++i) v = (v << 8) | p[at + static_cast<std::size_t>(i)];
    return v;
}

// One value of `format` (XDI & 3) at `at`; its size in `size`.
double value(std::span<const std::uint8_t> p, std::size_t at, int format) {
    switch (format) {
        case 0: {
            const std::uint32_t bits = be(p, at, 4);
            float f;
            std::memcpy(&f, &bits, 4);
            return f;
        }
        case 1:  // fixed 12.20: int32 / 2^20
            return static_cast<std::int32_t>(be(p, at, 4)) / 1048576.0;
        case 2: {  // fixed 16.32: u32 fraction, then int16 integer part
            const double fraction = be(p, at, 4) / 4294967296.0;
            const auto integer = static_cast<std::int16_t>(be(p, at + 4, 2));
            return integer + fraction;
        }
        default: {
            const std::uint64_t bits =
                (static_cast<std::uint64_t>(be(p, at, 4)) << 32) | be(p, at + 4, 4);
            double d;
            std::memcpy(&d, &bits, 8);
            return d;
        }
    }
}
constexpr int kFormatBytes[4] = {4, 4, 6, 8};

// Reads `n` values of the packet's format; false when its size is not n of them.
bool values(std::span<const std::uint8_t> payload, int format, int n, double* out) {
    if (payload.size() != static_cast<std::size_t>(n * kFormatBytes[format])) return false;
    for (int i = 0; i < n; ++i) {
        out[i] = value(payload, static_cast<std::size_t>(i * kFormatBytes[format]), format);
        if (!std::isfinite(out[i])) return false;
    }
    return true;
}

// Body to NED from body to the XDI's earth frame (bits 2-3: 0 ENU, 1 NED, 2 NWU).
std::optional<Quat> toNed(const Quat& q, int frame) {
    switch (frame) {
        case 0:
            return enuToNed(q);
        case 1:
            return q.normalized();
        case 2:
            return nwuToNed(q);
        default:
            return std::nullopt;
    }
}
const char* kFrameNames[3] = {"ENU", "NED", "NWU"};
}  // namespace

void XsensDecoder::feed(std::span<const std::uint8_t> bytes, DecodedBatch& out) {
    buffer_.insert(buffer_.end(), bytes.begin(), bytes.end());
    std::size_t i = 0;
    while (i < buffer_.size()) {
        if (buffer_[i] != kPreamble) {
            ++stats_.garbage_bytes;
            ++i;
            continue;
        }
        if (buffer_.size() - i < 4) break;
        std::size_t header = 4, length = buffer_[i + 3];
        if (length == 0xFF) {
            if (buffer_.size() - i < 6) break;
            length = (static_cast<std::size_t>(buffer_[i + 4]) << 8) | buffer_[i + 5];
            header = 6;
        }
        if (buffer_[i + 1] != kBusMaster || length > kMaxPayload) {
            ++stats_.garbage_bytes;  // not a frame start: look for the next preamble
            ++i;
            continue;
        }
        if (buffer_.size() - i < header + length + 1) break;
        std::uint8_t sum = 0;
        for (std::size_t k = i + 1; k < i + header + length + 1; ++k)
            sum = static_cast<std::uint8_t>(sum + buffer_[k]);
        if (sum != 0) {
            ++stats_.frames_bad_checksum;
            ++stats_.garbage_bytes;
            ++i;  // a preamble inside damaged bytes: resynchronise from the next byte
            continue;
        }
        const std::uint8_t mid = buffer_[i + 2];
        const std::span<const std::uint8_t> data(buffer_.data() + i + header, length);
        if (mid == kMtData2)
            message(data, out);
        else
            ++other_messages_;
        i += header + length + 1;
    }
    buffer_.erase(buffer_.begin(), buffer_.begin() + static_cast<std::ptrdiff_t>(i));
}

void XsensDecoder::message(std::span<const std::uint8_t> data, DecodedBatch& out) {
    std::optional<std::uint16_t> counter;
    std::optional<double> time_s;
    std::optional<Quat> attitude;
    std::optional<Vec3> acc, gyro, mag;
    std::size_t at = 0;
    while (at < data.size()) {
        if (data.size() - at < 3) {
            ++stats_.frames_bad_length;
            return;
        }
        const auto xdi = static_cast<std::uint16_t>(be(data, at, 2));
        const std::size_t size = data[at + 2];
        if (data.size() - at - 3 < size) {
            ++stats_.frames_bad_length;
            return;
        }
        const auto payload = data.subspan(at + 3, size);
        at += 3 + size;
        const int format = xdi & 0x3, frame = (xdi >> 2) & 0x3;
        double v[4];
        bool ok = true;
        switch (xdi & 0xFFF0) {
            case 0x1020:
                ok = size == 2;
                if (ok) counter = static_cast<std::uint16_t>(be(payload, 0, 2));
                break;
            case 0x1060:
                ok = size == 4;
                if (ok) time_s = be(payload, 0, 4) / 10000.0;
                break;
            case 0x2010:
                // A damaged quaternion is not near unit length.
                ok = values(payload, format, 4, v) &&
                     std::abs(Eigen::Vector4d(v[0], v[1], v[2], v[3]).norm() - 1.0) < 0.01;
                if (ok) {
                    attitude = toNed(Quat(v[0], v[1], v[2], v[3]), frame);
                    ok = attitude.has_value();
                }
                break;
            case 0x2030:
                ok = values(payload, format, 3, v) && std::abs(v[1]) <= 90.0 + 1e-6 &&
                     std::abs(v[0]) <= 360.0 && std::abs(v[2]) <= 360.0;
                if (ok) {
                    constexpr double d = std::numbers::pi / 180.0;
                    attitude = toNed(quatFromEuler({v[0] * d, v[1] * d, v[2] * d}), frame);
                    ok = attitude.has_value();
                }
                break;
            case 0x4020:
                ok = values(payload, format, 3, v);
                if (ok) acc = Vec3(v[0], v[1], v[2]);
                break;
            case 0x8020:
                ok = values(payload, format, 3, v);
                if (ok) gyro = Vec3(v[0], v[1], v[2]);
                break;
            case 0xC020:
                ok = values(payload, format, 3, v);
                if (ok) mag = Vec3(v[0], v[1], v[2]) * kXsensFieldUT;
                break;
            default:
                break;  // an output this decoder does not read
        }
        if (!ok) {
            ++stats_.frames_bad_length;
            return;
        }
        if ((xdi & 0xFFF0) == 0x2010 || (xdi & 0xFFF0) == 0x2030) frame_ = kFrameNames[frame];
    }
    ++stats_.frames_accepted;
    if (counter) countSequence(*counter, 16);
    if (acc && gyro) {
        DecodedSample d;
        d.sample.t_s = time_s ? *time_s : std::numeric_limits<double>::quiet_NaN();
        d.sample.acc_mps2 = *acc;
        d.sample.gyro_radps = *gyro;
        d.sample.mag_uT = mag ? *mag : Vec3::Zero();
        d.reference = attitude;
        if (counter) d.sequence = *counter;
        if (!acceptReadings(d.sample)) return;
        out.samples.push_back(d);
    } else if (attitude) {
        ++stats_.references_alone;
        out.references.push_back(
            {time_s ? *time_s : std::numeric_limits<double>::quiet_NaN(), *attitude});
    }
}

std::string XsensDecoder::describe() const {
    std::string out = frame_.empty()
                          ? std::string()
                          : "Xsens MTData2, orientation in " + frame_ + " (turned to NED)";
    if (other_messages_)
        out += (out.empty() ? "" : ", ") + std::to_string(other_messages_) + " other Xbus messages";
    return out;
}

}  // namespace imuwb::protocol
