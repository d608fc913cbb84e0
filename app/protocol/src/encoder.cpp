// SPDX-License-Identifier: GPL-3.0-or-later
#include "imuwb/protocol/encoder.h"

#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <numbers>
#include <stdexcept>

#include "earth_frames.h"
#include "imuwb/protocol/mavlink.h"
#include "imuwb_frame.h"
#include "motioncal_decoder.h"
#include "vectornav_decoder.h"
#include "xsens_decoder.h"

namespace imuwb::protocol {

namespace {

std::vector<std::uint8_t> bytesOf(const std::string& s) { return {s.begin(), s.end()}; }

std::vector<std::uint8_t> nativeFrame(const WireSample& w) {
    imuwb_frame_sample f{};
    f.sequence = w.sequence;
    f.time_us = static_cast<std::uint64_t>(std::llround(std::max(0.0, w.sample.t_s) * 1e6));
    for (int i = 0; i < 3; ++i) {
        f.acc_mps2[i] = static_cast<float>(w.sample.acc_mps2(i));
        f.gyro_radps[i] = static_cast<float>(w.sample.gyro_radps(i));
        f.mag_uT[i] = static_cast<float>(w.sample.mag_uT(i));
    }
    if (w.reference) {
        f.has_quat = 1;
        f.quat_wxyz[0] = static_cast<float>(w.reference->w());
        f.quat_wxyz[1] = static_cast<float>(w.reference->x());
        f.quat_wxyz[2] = static_cast<float>(w.reference->y());
        f.quat_wxyz[3] = static_cast<float>(w.reference->z());
    }
    if (w.sample.hasTemperature()) {
        f.has_temperature = 1;
        f.temperature_C = static_cast<float>(w.sample.temp_C);
    }
    std::array<std::uint8_t, IMUWB_FRAME_MAX_ENCODED> buffer{};
    const std::size_t n = imuwb_frame_encode(&f, buffer.data());
    return {buffer.begin(), buffer.begin() + static_cast<std::ptrdiff_t>(n)};
}

std::vector<std::uint8_t> motionCalLine(const WireSample& w) {
    auto counts = [](double v) {
        return static_cast<long>(std::clamp(std::round(v), -32768.0, 32767.0));
    };
    const Vec3 a = w.sample.acc_mps2 * (kMotionCalAccCountsPerG / kStandardGravity_mps2);
    const Vec3 g = w.sample.gyro_radps * (180.0 / std::numbers::pi * kMotionCalGyroCountsPerDps);
    const Vec3 m = w.sample.mag_uT * kMotionCalMagCountsPerUT;
    char line[160];
    std::snprintf(line, sizeof line, "Raw:%ld,%ld,%ld,%ld,%ld,%ld,%ld,%ld,%ld\r\n", counts(a.x()),
                  counts(a.y()), counts(a.z()), counts(g.x()), counts(g.y()), counts(g.z()),
                  counts(m.x()), counts(m.y()), counts(m.z()));
    return bytesOf(line);
}

std::vector<std::uint8_t> asciiLine(const WireSample& w) {
    const ImuSample& s = w.sample;
    char line[320];
    std::snprintf(line, sizeof line, "%.6f,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g\n", s.t_s,
                  s.acc_mps2.x(), s.acc_mps2.y(), s.acc_mps2.z(), s.gyro_radps.x(),
                  s.gyro_radps.y(), s.gyro_radps.z(), s.mag_uT.x(), s.mag_uT.y(), s.mag_uT.z());
    std::string text = line;
    if (w.sequence == 0) text = asciiHeaderLine() + text;
    return bytesOf(text);
}

std::vector<std::uint8_t> mavlinkFrames(const WireSample& w) {
    namespace mv = mavlink;
    std::vector<std::uint8_t> out;
    // A fixed start near 2026 in the signing clock (10 us since 2015-01-01), so that a replayed
    // board run signs the same bytes.
    constexpr std::uint64_t kSigningStart = 37'000'000'000'000ull;
    std::uint64_t timestamp =
        kSigningStart + static_cast<std::uint64_t>(std::llround(std::max(0.0, w.sample.t_s) * 1e5));
    auto append = [&](std::vector<std::uint8_t> frame) {
        if (w.mavlink_key) frame = mv::sign(std::move(frame), *w.mavlink_key, 0, timestamp++);
        out.insert(out.end(), frame.begin(), frame.end());
    };
    const auto seq = static_cast<std::uint8_t>(w.sequence * (w.reference ? 2 : 1));
    if (w.sequence % 100 == 0) {
        mv::Frame hb;
        hb.message = mv::kHeartbeat;
        hb.payload.assign(9, 0);
        hb.payload[4] = 2;  // MAV_TYPE_QUADROTOR
        hb.payload[5] = w.mavlink_autopilot;
        hb.payload[8] = 3;  // mavlink_version
        hb.sequence = seq;
        append(mv::encode(hb));
        if (!w.serial_number.empty()) {
            mv::Frame version;
            version.message = mv::kAutopilotVersion;
            version.sequence = seq;
            mv::putU64(version.payload, 8, std::stoull(w.serial_number, nullptr, 16));
            append(mv::encode(version));
        }
    }
    mv::Frame imu;
    imu.message = mv::kHighresImu;
    imu.sequence = seq;
    const ImuSample& s = w.sample;
    mv::putU64(imu.payload, 0,
               static_cast<std::uint64_t>(std::llround(std::max(0.0, s.t_s) * 1e6)));
    for (int i = 0; i < 3; ++i) {
        mv::putF32(imu.payload, 8 + 4 * i, static_cast<float>(s.acc_mps2(i)));
        mv::putF32(imu.payload, 20 + 4 * i, static_cast<float>(s.gyro_radps(i)));
        mv::putF32(imu.payload, 32 + 4 * i, static_cast<float>(s.mag_uT(i) / 100.0));  // gauss
    }
    // fields_updated: acc, gyro, the magnetometer when the sample has a reading (bits 6-8), and
    // bit 12 with the temperature [deg C] at 56.
    mv::putF32(imu.payload, 56, s.hasTemperature() ? static_cast<float>(s.temp_C) : 0.0f);
    const std::uint16_t updated = static_cast<std::uint16_t>(
        0x003F | (s.hasMagnetometerReading() ? 0x01C0 : 0) | (s.hasTemperature() ? 0x1000 : 0));
    mv::putU16(imu.payload, 60, updated);
    append(mv::encode(imu));
    if (w.reference) {
        mv::Frame att;
        att.message = mv::kAttitudeQuaternion;
        att.sequence = static_cast<std::uint8_t>(seq + 1);
        mv::putU32(att.payload, 0, static_cast<std::uint32_t>(std::llround(s.t_s * 1e3)));
        mv::putF32(att.payload, 4, static_cast<float>(w.reference->w()));
        mv::putF32(att.payload, 8, static_cast<float>(w.reference->x()));
        mv::putF32(att.payload, 12, static_cast<float>(w.reference->y()));
        mv::putF32(att.payload, 16, static_cast<float>(w.reference->z()));
        append(mv::encode(att));
    }
    return out;
}

// $VNQMR (attitude and IMU) with a reference, $VNIMU (IMU only) without; the 8-bit checksum.
std::vector<std::uint8_t> vectorNavLine(const WireSample& w) {
    const ImuSample& s = w.sample;
    const Vec3 mag_gauss = s.mag_uT / 100.0;
    char body[320];
    if (w.reference) {
        const Quat& q = *w.reference;  // (q0, q1, q2, q3) = (x, y, z, w)
        std::snprintf(
            body, sizeof body,
            "VNQMR,%+.6f,%+.6f,%+.6f,%+.6f,%+.5f,%+.5f,%+.5f,%+.4f,%+.4f,%+.4f,%+.6f,%+.6f,"
            "%+.6f",
            q.x(), q.y(), q.z(), q.w(), mag_gauss.x(), mag_gauss.y(), mag_gauss.z(), s.acc_mps2.x(),
            s.acc_mps2.y(), s.acc_mps2.z(), s.gyro_radps.x(), s.gyro_radps.y(), s.gyro_radps.z());
    } else {
        std::snprintf(body, sizeof body,
                      "VNIMU,%+.5f,%+.5f,%+.5f,%+.4f,%+.4f,%+.4f,%+.6f,%+.6f,%+.6f,%+.1f,%+.3f",
                      mag_gauss.x(), mag_gauss.y(), mag_gauss.z(), s.acc_mps2.x(), s.acc_mps2.y(),
                      s.acc_mps2.z(), s.gyro_radps.x(), s.gyro_radps.y(), s.gyro_radps.z(),
                      s.hasTemperature() ? s.temp_C : 25.0, 101.325);
    }
    char line[340];
    std::snprintf(line, sizeof line, "$%s*%02X\r\n", body, vectorNavChecksum8(body));
    std::string text = line;
    if (!w.serial_number.empty() && w.sequence % 100 == 0) {
        const std::string reply = "VNRRG,03," + w.serial_number;
        std::snprintf(line, sizeof line, "$%s*%02X\r\n", reply.c_str(), vectorNavChecksum8(reply));
        text = line + text;
    }
    return bytesOf(text);
}

// MTData2: PacketCounter, SampleTimeFine, (Quaternion in ENU, the unit's default frame),
// Acceleration, RateOfTurn, MagneticField, all float32 big-endian.
std::vector<std::uint8_t> xsensFrame(const WireSample& w) {
    std::vector<std::uint8_t> data;
    auto u16 = [&](std::uint32_t v) {
        data.push_back(static_cast<std::uint8_t>(v >> 8));
        data.push_back(static_cast<std::uint8_t>(v));
    };
    auto u32 = [&](std::uint32_t v) {
        u16(v >> 16);
        u16(v & 0xFFFF);
    };
    auto floats = [&](std::uint16_t xdi, std::initializer_list<double> values) {
        u16(xdi);
        data.push_back(static_cast<std::uint8_t>(4 * values.size()));
        for (const double v : values) {
            const auto f = static_cast<float>(v);
            std::uint32_t bits;
            std::memcpy(&bits, &f, 4);
            u32(bits);
        }
    };
    u16(0x1020);
    data.push_back(2);
    u16(w.sequence & 0xFFFF);
    u16(0x1060);
    data.push_back(4);
    u32(static_cast<std::uint32_t>(std::llround(std::max(0.0, w.sample.t_s) * 1e4)));
    if (w.reference) {
        const Quat q = nedToEnu(*w.reference);
        floats(0x2010, {q.w(), q.x(), q.y(), q.z()});
    }
    const ImuSample& s = w.sample;
    floats(0x4020, {s.acc_mps2.x(), s.acc_mps2.y(), s.acc_mps2.z()});
    floats(0x8020, {s.gyro_radps.x(), s.gyro_radps.y(), s.gyro_radps.z()});
    const Vec3 m = s.mag_uT / kXsensFieldUT;
    floats(0xC020, {m.x(), m.y(), m.z()});
    std::vector<std::uint8_t> out{0xFA, 0xFF, 0x36};
    if (data.size() <= 254) {
        out.push_back(static_cast<std::uint8_t>(data.size()));
    } else {
        out.push_back(0xFF);
        out.push_back(static_cast<std::uint8_t>(data.size() >> 8));
        out.push_back(static_cast<std::uint8_t>(data.size()));
    }
    out.insert(out.end(), data.begin(), data.end());
    std::uint8_t sum = 0;
    for (std::size_t i = 1; i < out.size(); ++i) sum = static_cast<std::uint8_t>(sum + out[i]);
    out.push_back(static_cast<std::uint8_t>(-sum));
    return out;
}

// x-IMU3 binary messages (ximu3_decoder.h) of one sample, in the order the decoder pairs them:
// the temperature and the field before the inertial message they go with, the quaternion (in
// the device's default NWU) after it with the same timestamp.
std::vector<std::uint8_t> ximu3Messages(const WireSample& w) {
    const auto timestamp_us =
        static_cast<std::uint64_t>(std::llround(std::max(0.0, w.sample.t_s) * 1e6));
    std::vector<std::uint8_t> out;
    const auto message = [&](char id, std::initializer_list<double> values) {
        // Little-endian, as MAVLink's fields are.
        std::vector<std::uint8_t> raw(1 + 8 + 4 * values.size());
        raw[0] = static_cast<std::uint8_t>(0x80 + id);
        mavlink::putU64(raw, 1, timestamp_us);
        std::size_t at = 9;
        for (const double v : values) {
            mavlink::putF32(raw, at, static_cast<float>(v));
            at += 4;
        }
        for (const std::uint8_t b : raw) {  // byte stuffing: LF -> DB DC, DB -> DB DD
            if (b == 0x0A || b == 0xDB) {
                out.push_back(0xDB);
                out.push_back(b == 0x0A ? 0xDC : 0xDD);
            } else {
                out.push_back(b);
            }
        }
        out.push_back(0x0A);
    };
    const ImuSample& s = w.sample;
    if (s.hasTemperature()) message('T', {s.temp_C});
    if (s.hasMagnetometerReading()) {
        const Vec3 m = s.mag_uT / kNormalisedFieldUT;
        message('M', {m.x(), m.y(), m.z()});
    }
    const Vec3 gyro_dps = s.gyro_radps / kRadPerDeg, acc_g = s.acc_mps2 / kStandardGravity_mps2;
    message('I', {gyro_dps.x(), gyro_dps.y(), gyro_dps.z(), acc_g.x(), acc_g.y(), acc_g.z()});
    if (!w.serial_number.empty() && w.sequence % 100 == 0) {
        // The device's reply to a ping, which a host sends to learn what it is connected to.
        const std::string ping =
            "{\"ping\":{\"interface\":\"Serial\",\"name\":\"x-IMU3\",\"sn\":\"" + w.serial_number +
            "\"}}\n";
        out.insert(out.end(), ping.begin(), ping.end());
    }
    if (w.reference) {
        // NED -> NWU is the same half turn about north as NWU -> NED.
        const Quat q = nwuToNed(*w.reference);
        message('Q', {q.w(), q.x(), q.y(), q.z()});
    }
    return out;
}

}  // namespace

std::string asciiHeaderLine() {
    return "t_s,acc_x_mps2,acc_y_mps2,acc_z_mps2,gyro_x_radps,gyro_y_radps,gyro_z_radps,mag_x_uT,"
           "mag_y_uT,mag_z_uT\n";
}

std::vector<std::uint8_t> encodeSample(const std::string& format, const WireSample& w) {
    if (format == "native") return nativeFrame(w);
    if (format == "motioncal") return motionCalLine(w);
    if (format == "ascii") return asciiLine(w);
    if (format == "mavlink") return mavlinkFrames(w);
    if (format == "vectornav") return vectorNavLine(w);
    if (format == "xsens") return xsensFrame(w);
    if (format == "ximu3") return ximu3Messages(w);
    throw std::invalid_argument("no encoder for format '" + format +
                                "' (native, ascii, motioncal, mavlink, vectornav, xsens, ximu3)");
}

}  // namespace imuwb::protocol
