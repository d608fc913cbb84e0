// SPDX-License-Identifier: GPL-3.0-or-later
#include "vectornav_decoder.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <limits>
#include <numbers>

namespace imuwb::protocol {

namespace {
constexpr double kDeg = std::numbers::pi / 180.0;
constexpr double kMicroteslaPerGauss = 100.0;

int hexDigit(char c) {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    return -1;
}

std::optional<std::uint32_t> parseHex(std::string_view digits) {
    std::uint32_t v = 0;
    for (const char c : digits) {
        const int d = hexDigit(c);
        if (d < 0) return std::nullopt;
        v = v * 16 + static_cast<std::uint32_t>(d);
    }
    return v;
}

// Body to NED from a 3-2-1 yaw, pitch, roll [deg] (frames.h's EulerZyx is the same sequence).
Quat fromYawPitchRoll(double yaw_deg, double pitch_deg, double roll_deg) {
    return quatFromEuler({roll_deg * kDeg, pitch_deg * kDeg, yaw_deg * kDeg});
}

// (q0, q1, q2, q3) with q3 the scalar; nullopt unless near unit length (a damaged field).
std::optional<Quat> fromVectorNavQuaternion(const double* q) {
    const Quat out(q[3], q[0], q[1], q[2]);
    const double n = out.norm();
    if (!(std::abs(n - 1.0) < 0.01)) return std::nullopt;
    return out.normalized();
}
}  // namespace

std::uint8_t vectorNavChecksum8(std::string_view body) {
    std::uint8_t x = 0;
    for (const char c : body) x ^= static_cast<std::uint8_t>(c);
    return x;
}

std::uint16_t vectorNavCrc16(std::string_view body) {
    // CRC-16-CCITT, polynomial 0x1021, initial value 0, no reflection (CRC-16/XMODEM).
    std::uint16_t crc = 0;
    for (const char c : body) {
        crc ^= static_cast<std::uint16_t>(static_cast<std::uint8_t>(c) << 8);
        for (int i = 0; i < 8; ++i)
            crc = static_cast<std::uint16_t>(crc & 0x8000 ? (crc << 1) ^ 0x1021 : crc << 1);
    }
    return crc;
}

void VectorNavDecoder::feed(std::span<const std::uint8_t> bytes, DecodedBatch& out) {
    lines_.feed(bytes, stats_, [&](const std::string& l) { line(l, out); });
}

void VectorNavDecoder::line(const std::string& text, DecodedBatch& out) {
    const std::size_t start = text.find("$VN");
    if (start == std::string::npos) {
        stats_.garbage_bytes += text.size();
        return;
    }
    stats_.garbage_bytes += start;
    const std::string_view l = std::string_view(text).substr(start);
    const std::size_t star = l.rfind('*');
    if (star == std::string_view::npos || star < 6) {
        ++stats_.frames_bad_length;
        return;
    }
    const std::string_view body = l.substr(1, star - 1), check = l.substr(star + 1);
    if (check == "XX" || check == "XXXX") {
        ++unchecked_;
    } else if (check.size() == 2) {
        const auto v = parseHex(check);
        if (!v || *v != vectorNavChecksum8(body)) {
            ++stats_.frames_bad_checksum;
            return;
        }
    } else if (check.size() == 4) {
        const auto v = parseHex(check);
        if (!v || *v != vectorNavCrc16(body)) {
            ++stats_.frames_bad_checksum;
            return;
        }
    } else {
        ++stats_.frames_bad_length;
        return;
    }
    const std::string_view type = body.substr(2, 3);
    const std::string_view fields = body.size() > 6 ? body.substr(6) : std::string_view();
    auto numbers = [&](std::size_t n) {
        return parseNumberFields(fields, fields_) && fields_.size() == n;
    };
    const bool attitude_only = type == "YPR" || type == "QTN";
    const bool with_imu = type == "YMR" || type == "QMR";
    if (type == "IMU") {
        // Register 54: mag, acc, gyro (uncompensated), temperature [C], pressure [kPa].
        if (!numbers(11)) {
            ++stats_.frames_bad_length;
            return;
        }
        ++stats_.frames_accepted;
        last_type_ = "IMU";
        DecodedSample d;
        d.sample.t_s = std::numeric_limits<double>::quiet_NaN();
        d.sample.mag_uT = Vec3(fields_[0], fields_[1], fields_[2]) * kMicroteslaPerGauss;
        d.sample.acc_mps2 = Vec3(fields_[3], fields_[4], fields_[5]);
        d.sample.gyro_radps = Vec3(fields_[6], fields_[7], fields_[8]);
        d.sample.temp_C = fields_[9];
        if (!acceptReadings(d.sample)) return;
        flagImplausible(d.sample);
        out.samples.push_back(d);
        return;
    }
    if (type == "RRG" && fields.substr(0, 3) == "03,") {
        // Reading register 3 (serial number) replies $VNRRG,03,<serial>: the board's identity.
        const std::string_view serial = fields.substr(3);
        const bool plain = !serial.empty() && serial.size() <= 32 &&
                           std::all_of(serial.begin(), serial.end(), [](char c) {
                               return std::isalnum(static_cast<unsigned char>(c)) != 0;
                           });
        if (plain) device_identity_ = "vectornav:" + std::string(serial);
    }
    if (!attitude_only && !with_imu) {
        ++stats_.frames_accepted;  // a register reply or an output this decoder does not read
        out.messages.emplace_back(l.substr(0, star));
        return;
    }
    const bool quaternion = type[0] == 'Q';
    const std::size_t n = (quaternion ? 4 : 3) + (with_imu ? 9 : 0);
    if (!numbers(n)) {
        ++stats_.frames_bad_length;
        return;
    }
    std::optional<Quat> attitude =
        quaternion ? fromVectorNavQuaternion(fields_.data())
                   : std::optional<Quat>(fromYawPitchRoll(fields_[0], fields_[1], fields_[2]));
    if (!attitude ||
        (!quaternion && (std::abs(fields_[1]) > 90.0 + 1e-6 || std::abs(fields_[0]) > 360.0 ||
                         std::abs(fields_[2]) > 360.0))) {
        ++stats_.frames_bad_length;
        return;
    }
    ++stats_.frames_accepted;
    last_type_ = std::string(type);
    if (attitude_only) {
        out.references.push_back({std::numeric_limits<double>::quiet_NaN(), *attitude});
        ++stats_.references_alone;
        return;
    }
    const std::size_t k = quaternion ? 4 : 3;
    DecodedSample d;
    d.sample.t_s = std::numeric_limits<double>::quiet_NaN();
    d.sample.mag_uT = Vec3(fields_[k], fields_[k + 1], fields_[k + 2]) * kMicroteslaPerGauss;
    d.sample.acc_mps2 = Vec3(fields_[k + 3], fields_[k + 4], fields_[k + 5]);
    d.sample.gyro_radps = Vec3(fields_[k + 6], fields_[k + 7], fields_[k + 8]);
    d.reference = attitude;
    if (!acceptReadings(d.sample)) return;
    flagImplausible(d.sample);
    out.samples.push_back(d);
}

std::string VectorNavDecoder::describe() const {
    std::string out = last_type_.empty() ? std::string() : "VectorNav $VN" + last_type_;
    if (unchecked_)
        out += (out.empty() ? "" : ", ") + std::to_string(unchecked_) +
               " lines with *XX (error detection off) taken unchecked";
    return out;
}

}  // namespace imuwb::protocol
