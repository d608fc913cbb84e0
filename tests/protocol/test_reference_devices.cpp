// SPDX-License-Identifier: GPL-3.0-or-later
// The reference devices' formats (issue 16, point 2) against the manuals' own facts
// (../shared/notes/reference-devices.md), with frames built here byte by byte rather than by
// the workbench's encoders: VectorNav ASCII's checksum and CRC, its attitude conventions, and
// Xsens MTData2's checksum, number formats, earth frames and packet counter.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <numbers>

#include "imuwb/protocol/decoder.h"
#include "imuwb/protocol/encoder.h"
#include "vectornav_decoder.h"
#include "xsens_decoder.h"

using namespace imuwb;
using namespace imuwb::protocol;

namespace {
using Bytes = std::vector<std::uint8_t>;
constexpr double kDeg = std::numbers::pi / 180.0;

DecodedBatch decode(const std::string& format, const Bytes& bytes,
                    std::unique_ptr<Decoder>* keep = nullptr) {
    auto decoder = makeDecoder(format);
    DecodedBatch out;
    decoder->feed(bytes, out);
    decoder->finish(out);
    if (keep) *keep = std::move(decoder);
    return out;
}

Bytes text(const std::string& s) { return {s.begin(), s.end()}; }

std::string vnLine(const std::string& body) {
    char check[8];
    std::snprintf(check, sizeof check, "*%02X", vectorNavChecksum8(body));
    return "$" + body + check + "\r\n";
}

// An Xbus message: FA FF MID LEN DATA CS (the checksum makes BID..CS sum to 0).
Bytes xbus(std::uint8_t mid, const Bytes& data) {
    Bytes out{0xFA, 0xFF, mid};
    if (data.size() > 254) {
        out.push_back(0xFF);
        out.push_back(static_cast<std::uint8_t>(data.size() >> 8));
        out.push_back(static_cast<std::uint8_t>(data.size()));
    } else {
        out.push_back(static_cast<std::uint8_t>(data.size()));
    }
    out.insert(out.end(), data.begin(), data.end());
    std::uint8_t sum = 0;
    for (std::size_t i = 1; i < out.size(); ++i) sum = static_cast<std::uint8_t>(sum + out[i]);
    out.push_back(static_cast<std::uint8_t>(0x100 - sum));
    return out;
}

void putU16(Bytes& b, std::uint32_t v) {
    b.push_back(static_cast<std::uint8_t>(v >> 8));
    b.push_back(static_cast<std::uint8_t>(v));
}
void putF32(Bytes& b, float f) {
    std::uint32_t bits;
    std::memcpy(&bits, &f, 4);
    putU16(b, bits >> 16);
    putU16(b, bits & 0xFFFF);
}
void packetF32(Bytes& b, std::uint16_t xdi, std::initializer_list<float> values) {
    putU16(b, xdi);
    b.push_back(static_cast<std::uint8_t>(4 * values.size()));
    for (float v : values) putF32(b, v);
}
}  // namespace

TEST(VectorNav, ChecksumsMatchTheManualsExamples) {
    // UM001 §3.8.2's examples, and CRC-16/XMODEM's check value.
    EXPECT_EQ(vectorNavChecksum8("VNWNV"), 0x57);
    EXPECT_EQ(vectorNavChecksum8("VNRRG,05,115200"), 0x5D);
    EXPECT_EQ(vectorNavCrc16("123456789"), 0x31C3);
}

TEST(VectorNav, YmrIsASampleWithItsAttitudeInTheManualsConvention) {
    const std::string line = vnLine(
        "VNYMR,+010.000,-005.000,+002.000,+0.2000,+0.0100,+0.4000,+0.100,-0.200,-9.800,+0.010000,"
        "-0.020000,+0.030000");
    std::unique_ptr<Decoder> d;
    const auto out = decode("vectornav", text(line), &d);
    ASSERT_EQ(out.samples.size(), 1u);
    const auto& s = out.samples[0];
    EXPECT_TRUE(std::isnan(s.sample.t_s));         // ASCII output has no clock
    EXPECT_NEAR(s.sample.mag_uT.x(), 20.0, 1e-9);  // gauss -> uT
    EXPECT_NEAR(s.sample.acc_mps2.z(), -9.8, 1e-9);
    EXPECT_NEAR(s.sample.gyro_radps.y(), -0.02, 1e-12);
    ASSERT_TRUE(s.reference);
    // Yaw 10, pitch -5, roll 2 deg: a 3-2-1 sequence, body to NED.
    const Quat expected = Quat(Eigen::AngleAxisd(10 * kDeg, Vec3::UnitZ())) *
                          Quat(Eigen::AngleAxisd(-5 * kDeg, Vec3::UnitY())) *
                          Quat(Eigen::AngleAxisd(2 * kDeg, Vec3::UnitX()));
    EXPECT_LT(s.reference->angularDistance(expected), 1e-9);
    EXPECT_EQ(d->stats().frames_accepted, 1u);
}

TEST(VectorNav, QuaternionIsScalarLast) {
    // 90 deg of yaw: (q0, q1, q2, q3) = (0, 0, sin 45, cos 45); the body's x points east.
    const auto out =
        decode("vectornav", text(vnLine("VNQTN,+0.000000,+0.000000,+0.707107,+0.707107")));
    ASSERT_EQ(out.references.size(), 1u);
    EXPECT_LT((out.references[0].attitude * Vec3::UnitX() - Vec3::UnitY()).norm(), 1e-5);
    EXPECT_TRUE(std::isnan(out.references[0].board_time_s));
}

TEST(VectorNav, QmrReadsAllThirteenFields) {
    // vnproglib 1.2's parseVNQMR skipped gyro y: every field is read here.
    const auto out = decode(
        "vectornav",
        text(vnLine("VNQMR,+0.000000,+0.000000,+0.000000,+1.000000,+0.2,+0.0,+0.4,+0.1,+0.2,-9.8,"
                    "+0.011,+0.022,+0.033")));
    ASSERT_EQ(out.samples.size(), 1u);
    EXPECT_NEAR(out.samples[0].sample.gyro_radps.y(), 0.022, 1e-12);
    EXPECT_NEAR(out.samples[0].sample.gyro_radps.z(), 0.033, 1e-12);
}

TEST(VectorNav, BadChecksumsAndDamagedLinesAreDroppedAndCounted) {
    const std::string good = vnLine("VNYPR,+010.000,-005.000,+002.000");
    std::string bad = good;
    bad[8] = '7';  // a digit changed: the XOR no longer matches
    const std::string crc_body = "VNYPR,+011.000,-005.000,+002.000";
    char crc[8];
    std::snprintf(crc, sizeof crc, "*%04X", vectorNavCrc16(crc_body));
    const std::string crc_line = "$" + crc_body + crc + "\r\n";
    std::string crc_bad = crc_line;
    crc_bad[3] = 'X';
    const std::string unchecked = "$VNYPR,+012.000,-005.000,+002.000*XX\r\n";
    const std::string pitch_out = vnLine("VNYPR,+010.000,-095.000,+002.000");
    const std::string short_line = vnLine("VNYMR,+010.000,-005.000");
    std::unique_ptr<Decoder> d;
    const auto out = decode(
        "vectornav",
        text("noise" + good + bad + crc_line + crc_bad + unchecked + pitch_out + short_line + good),
        &d);
    ASSERT_EQ(out.references.size(), 4u);  // good, CRC, unchecked, good
    EXPECT_NEAR(eulerFromQuat(out.references[1].attitude).yaw_rad, 11 * kDeg, 1e-9);
    EXPECT_EQ(d->stats().frames_bad_checksum, 2u);
    EXPECT_EQ(d->stats().frames_bad_length, 2u);  // pitch beyond 90, too few fields
    EXPECT_NE(d->describe().find("*XX"), std::string::npos);
}

TEST(Xsens, GoToConfigHasTheManualsChecksumAndIsNotData) {
    std::unique_ptr<Decoder> d;
    const auto out = decode("xsens", {0xFA, 0xFF, 0x30, 0x00, 0xD1}, &d);
    EXPECT_TRUE(out.empty());
    EXPECT_EQ(d->stats().frames_bad_checksum, 0u);
    EXPECT_EQ(d->stats().garbage_bytes, 0u);
    EXPECT_NE(d->describe().find("1 other Xbus messages"), std::string::npos);
}

TEST(Xsens, Mtdata2SampleWithAnEnuQuaternionBecomesBodyToNed) {
    Bytes data;
    putU16(data, 0x1020);
    data.push_back(2);
    putU16(data, 7);
    putU16(data, 0x1060);
    data.push_back(4);
    putU16(data, 0);
    putU16(data, 12345);                                // 1.2345 s in 10 kHz ticks
    packetF32(data, 0x2010, {1.0f, 0.0f, 0.0f, 0.0f});  // sensor axes = ENU
    packetF32(data, 0x4020, {0.1f, 0.2f, 9.81f});
    packetF32(data, 0x8020, {0.01f, -0.02f, 0.03f});
    packetF32(data, 0xC020, {0.4f, 0.0f, -0.8f});
    const auto out = decode("xsens", xbus(0x36, data));
    ASSERT_EQ(out.samples.size(), 1u);
    const auto& s = out.samples[0];
    EXPECT_NEAR(s.sample.t_s, 1.2345, 1e-9);
    EXPECT_EQ(s.sequence, 7u);
    EXPECT_NEAR(s.sample.acc_mps2.z(), 9.81, 1e-5);
    EXPECT_NEAR(s.sample.mag_uT.x(), 0.4 * kXsensFieldUT, 1e-4);
    ASSERT_TRUE(s.reference);
    // The sensor's x is east, its z up: in NED (0, 1, 0) and (0, 0, -1).
    EXPECT_LT((*s.reference * Vec3::UnitX() - Vec3::UnitY()).norm(), 1e-6);
    EXPECT_LT((*s.reference * Vec3::UnitZ() + Vec3::UnitZ()).norm(), 1e-6);
}

TEST(Xsens, FixedPointFormatsNwuEulerAndTheLongLength) {
    Bytes data;
    // Acceleration in fixed 12.20 (format 1): int32 / 2^20.
    putU16(data, 0x4021);
    data.push_back(12);
    for (const double v : {0.5, -1.25, 9.75}) {
        const auto fixed = static_cast<std::uint32_t>(static_cast<std::int32_t>(v * 1048576.0));
        putU16(data, fixed >> 16);
        putU16(data, fixed & 0xFFFF);
    }
    // Rate of turn in fixed 16.32 (format 2): u32 fraction, then int16.
    putU16(data, 0x8022);
    data.push_back(18);
    for (const double v : {0.25, -0.5, 1.5}) {
        const double whole = std::floor(v);
        const auto fraction = static_cast<std::uint32_t>((v - whole) * 4294967296.0);
        putU16(data, fraction >> 16);
        putU16(data, fraction & 0xFFFF);
        putU16(data, static_cast<std::uint16_t>(static_cast<std::int16_t>(whole)));
    }
    // Euler angles in NWU (frame bits 0x8): yaw 0 there is north, the body's y west.
    packetF32(data, 0x2038, {0.0f, 0.0f, 0.0f});
    // Padding outputs this decoder does not read, to pass 254 bytes (the extended length).
    while (data.size() < 300) packetF32(data, 0x0810, {25.0f});
    const auto out = decode("xsens", xbus(0x36, data));
    ASSERT_EQ(out.samples.size(), 1u);
    const auto& s = out.samples[0];
    EXPECT_NEAR(s.sample.acc_mps2.y(), -1.25, 1e-9);
    EXPECT_NEAR(s.sample.gyro_radps.x(), 0.25, 1e-9);
    EXPECT_NEAR(s.sample.gyro_radps.y(), -0.5, 1e-9);
    ASSERT_TRUE(s.reference);
    EXPECT_LT((*s.reference * Vec3::UnitX() - Vec3::UnitX()).norm(), 1e-6);  // north
    EXPECT_LT((*s.reference * Vec3::UnitY() + Vec3::UnitY()).norm(), 1e-6);  // west = -east
}

TEST(Xsens, BadChecksumAndCounterGapsAreCounted) {
    auto sample = [](std::uint16_t counter) {
        Bytes data;
        putU16(data, 0x1020);
        data.push_back(2);
        putU16(data, counter);
        packetF32(data, 0x4020, {0.0f, 0.0f, 9.81f});
        packetF32(data, 0x8020, {0.0f, 0.0f, 0.0f});
        return xbus(0x36, data);
    };
    Bytes stream;
    for (const std::uint16_t c : {65533, 65534, 65535, 0, 5}) {  // the counter wraps; 1..4 lost
        const Bytes m = sample(c);
        stream.insert(stream.end(), m.begin(), m.end());
    }
    Bytes damaged = sample(6);
    damaged[10] ^= 0x40;
    stream.insert(stream.end(), damaged.begin(), damaged.end());
    const Bytes last = sample(7);
    stream.insert(stream.end(), last.begin(), last.end());
    std::unique_ptr<Decoder> d;
    const auto out = decode("xsens", stream, &d);
    EXPECT_EQ(out.samples.size(), 6u);
    EXPECT_GE(d->stats().frames_bad_checksum, 1u);
    EXPECT_EQ(d->stats().samples_lost, 4u + 1u);  // 1..4, and the damaged 6
}

TEST(ReferenceDevices, EncodedStreamsRoundTripWithTheirAttitude) {
    for (const char* format : {"vectornav", "xsens"}) {
        Bytes bytes;
        std::vector<Quat> sent;
        for (int k = 0; k < 50; ++k) {
            WireSample w;
            w.sequence = static_cast<std::uint32_t>(k);
            w.sample.t_s = 0.01 * k;
            w.sample.acc_mps2 = Vec3(0.1 * k, -0.2, -9.8);
            w.sample.gyro_radps = Vec3(0.01, 0.02 * k, -0.03);
            w.sample.mag_uT = Vec3(20.0, -3.0, 42.0);
            w.reference = quatFromEuler({0.1 * k, -0.3, 0.05 * k - 1.0});
            sent.push_back(*w.reference);
            const Bytes f = encodeSample(format, w);
            bytes.insert(bytes.end(), f.begin(), f.end());
        }
        EXPECT_EQ(detectProtocol(bytes), std::string(format));
        const auto out = decode(format, bytes);
        ASSERT_EQ(out.samples.size(), 50u) << format;
        for (int k = 0; k < 50; ++k) {
            ASSERT_TRUE(out.samples[k].reference) << format;
            EXPECT_LT(out.samples[k].reference->angularDistance(sent[k]), 1e-5) << format << k;
        }
    }
}

// Reading register 3 replies with the serial number: the board's identity (anything but
// letters and digits is not one).
TEST(VectorNav, TheSerialNumberRegisterGivesTheBoardsIdentity) {
    std::unique_ptr<Decoder> d;
    decode("vectornav", text(vnLine("VNYPR,+010.000,-005.000,+002.000")), &d);
    EXPECT_EQ(d->deviceIdentity(), "");
    decode("vectornav",
           text(vnLine("VNRRG,03,0100012345") + vnLine("VNYPR,+010.000,-005.000,+002.000")), &d);
    EXPECT_EQ(d->deviceIdentity(), "vectornav:0100012345");
    decode("vectornav", text(vnLine("VNRRG,03,01 00;12")), &d);
    EXPECT_EQ(d->deviceIdentity(), "");
    decode("vectornav", text(vnLine("VNRRG,01,VN-100T-CR")), &d);
    EXPECT_EQ(d->deviceIdentity(), "") << "register 1 is the model, not the serial number";
}
