// SPDX-License-Identifier: GPL-3.0-or-later
// x-IMU3's messages against the user manual's own examples ("Communication protocol": each
// message for a timestamp of 1 s, ASCII and binary byte by byte, and the byte-stuffing table),
// built here rather than by the workbench's encoder; then what a stream of them becomes.
#include <gtest/gtest.h>

#include <cstring>
#include <stdexcept>

#include "imuwb/protocol/decoder.h"
#include "imuwb/protocol/encoder.h"

using namespace imuwb;
using namespace imuwb::protocol;

namespace {
using Bytes = std::vector<std::uint8_t>;

Bytes text(const std::string& s) { return {s.begin(), s.end()}; }

Bytes operator+(Bytes a, const Bytes& b) {
    a.insert(a.end(), b.begin(), b.end());
    return a;
}

DecodedBatch decode(const Bytes& bytes, std::unique_ptr<Decoder>* keep = nullptr,
                    const std::string& earth = {}) {
    DecoderOptions o;
    o.ximu3_earth = earth;
    auto decoder = makeDecoder("ximu3", o);
    DecodedBatch out;
    decoder->feed(bytes, out);
    decoder->finish(out);
    if (keep) *keep = std::move(decoder);
    return out;
}

// The manual's examples: timestamp 1 000 000 us, then the arguments.
const Bytes kInertialBinary = {0xC9, 0x40, 0x42, 0x0F, 0x00, 0x00, 0x00, 0x00, 0x00,
                               0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,
                               0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,
                               0x00, 0x00, 0x00, 0x00, 0x80, 0x3F, 0x0A};
const Bytes kMagnetometerBinary = {0xCD, 0x40, 0x42, 0x0F, 0x00, 0x00, 0x00, 0x00,
                                   0x00, 0x00, 0x00, 0x80, 0x3F, 0x00, 0x00, 0x00,
                                   0x00, 0x00, 0x00, 0x00, 0x00, 0x0A};
const Bytes kQuaternionBinary = {0xD1, 0x40, 0x42, 0x0F, 0x00, 0x00, 0x00, 0x00, 0x00,
                                 0x00, 0x00, 0x80, 0x3F, 0x00, 0x00, 0x00, 0x00, 0x00,
                                 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x0A};
const std::string kInertialAscii = "I,1000000,0.0000,0.0000,0.0000,0.0000,0.0000,1.0000\n";
const std::string kMagnetometerAscii = "M,1000000,1.0000,0.0000,0.0000\n";
const std::string kQuaternionAscii = "Q,1000000,1.0000,0.0000,0.0000,0.0000\n";

// A board lying flat and still: +1 g on its Z, its field along X, its AHRS at identity in NWU.
void expectTheFlatBoard(const DecodedBatch& out) {
    ASSERT_EQ(out.samples.size(), 1u);
    const DecodedSample& d = out.samples[0];
    EXPECT_DOUBLE_EQ(d.sample.t_s, 1.0);
    EXPECT_LT((d.sample.acc_mps2 - Vec3(0.0, 0.0, kStandardGravity_mps2)).norm(), 1e-9);
    EXPECT_EQ(d.sample.gyro_radps, Vec3::Zero());
    EXPECT_LT((d.sample.mag_uT - Vec3(kNormalisedFieldUT, 0.0, 0.0)).norm(), 1e-9);
    ASSERT_TRUE(d.reference);
    // NWU's identity is a half turn about north in NED, and then the attitude and the
    // accelerometer agree: gravity's reaction is +g on the board's Z (frames.h).
    EXPECT_LT(d.reference->angularDistance(Quat(0.0, 1.0, 0.0, 0.0)), 1e-9);
    EXPECT_LT((specificForceAtRest_mps2(*d.reference) - d.sample.acc_mps2).norm(), 1e-9);
}
}  // namespace

TEST(Ximu3, TheManualsBinaryExamplesAreOneSampleWithItsFieldAndAttitude) {
    std::unique_ptr<Decoder> d;
    expectTheFlatBoard(decode(kMagnetometerBinary + kInertialBinary + kQuaternionBinary, &d));
    EXPECT_EQ(d->stats().frames_accepted, 3u);
    EXPECT_EQ(d->stats().garbage_bytes, 0u);
    EXPECT_NE(d->describe().find("binary"), std::string::npos) << d->describe();
}

TEST(Ximu3, TheManualsAsciiExamplesAreTheSameSampleWithCrLfToo) {
    expectTheFlatBoard(decode(text(kMagnetometerAscii + kInertialAscii + kQuaternionAscii)));
    std::string crlf;
    for (const std::string& line : {kMagnetometerAscii, kInertialAscii, kQuaternionAscii})
        crlf += line.substr(0, line.size() - 1) + "\r\n";
    expectTheFlatBoard(decode(text(crlf)));
    // A stream may mix the two forms.
    expectTheFlatBoard(decode(text(kMagnetometerAscii) + kInertialBinary + text(kQuaternionAscii)));
}

TEST(Ximu3, TheQuaternionsEarthFrameIsTheDevicesSetting) {
    const Bytes stream = text(kInertialAscii + kQuaternionAscii);
    const auto ned = decode(stream, nullptr, "ned");
    ASSERT_EQ(ned.samples.size(), 1u);
    EXPECT_LT(ned.samples[0].reference->angularDistance(Quat::Identity()), 1e-9);
    // In ENU the identity puts the board's x east and its z up: in NED, y and -z.
    const auto enu = decode(stream, nullptr, "enu");
    const Quat& q = *enu.samples[0].reference;
    EXPECT_LT((q * Vec3::UnitX() - Vec3::UnitY()).norm(), 1e-9);
    EXPECT_LT((q * Vec3::UnitZ() + Vec3::UnitZ()).norm(), 1e-9);
    DecoderOptions o;
    o.ximu3_earth = "up";
    try {
        (void)makeDecoder("ximu3", o);
        FAIL() << "an unknown earth frame was taken";
    } catch (const std::invalid_argument& e) {
        EXPECT_NE(std::string(e.what()).find("nwu"), std::string::npos) << e.what();
    }
}

// The manual's table, example 4: 45 58 41 4D 50 DB 0A -> 45 58 41 4D 50 DB DD DB DC, then END.
// Here the same escapes inside an inertial message's timestamp (0x0ADB us).
TEST(Ximu3, ByteStuffingIsUndoneAndABadEscapeIsAMalformedMessage) {
    Bytes stuffed = {0xC9, 0xDB, 0xDD, 0xDB, 0xDC};  // timestamp bytes DB 0A
    for (int i = 0; i < 6; ++i) stuffed.push_back(0x00);
    for (int i = 0; i < 6; ++i) stuffed.insert(stuffed.end(), {0x00, 0x00, 0x00, 0x00});
    stuffed.push_back(0x0A);
    std::unique_ptr<Decoder> d;
    const auto out = decode(stuffed, &d);
    ASSERT_EQ(out.samples.size(), 1u);
    EXPECT_DOUBLE_EQ(out.samples[0].sample.t_s, 0x0ADB * 1e-6);
    EXPECT_EQ(d->stats().frames_bad_length, 0u);

    Bytes bad = stuffed;
    bad[2] = 0x00;  // DB 00 is no escape
    decode(bad, &d);
    EXPECT_EQ(d->stats().frames_bad_length, 1u);
    EXPECT_EQ(d->stats().frames_accepted, 0u);

    // The encoder stuffs what the decoder unstuffs (a reading whose float holds 0A and DB).
    WireSample w;
    w.sample.t_s = 0x0ADB * 1e-6;
    w.sample.acc_mps2 = Vec3(0.0, 0.0, -9.8);
    float f;
    const std::uint32_t bits = 0x3F0ADB0A;
    std::memcpy(&f, &bits, 4);
    w.sample.gyro_radps = Vec3(static_cast<double>(f) * kRadPerDeg, 0.0, 0.0);
    const auto again = decode(encodeSample("ximu3", w));
    ASSERT_EQ(again.samples.size(), 1u);
    EXPECT_NEAR(again.samples[0].sample.gyro_radps.x(), w.sample.gyro_radps.x(), 1e-9);
}

TEST(Ximu3, MalformedGarbageAndOtherMessagesAreCountedApart) {
    std::unique_ptr<Decoder> d;
    const std::string stream = std::string("hello\n") +                // garbage, 6 bytes with LF
                               "I,1000000,0.0000,0.0000,0.0000\n" +    // too few arguments
                               "I,-5,0,0,0,0,0,1\n" +                  // a negative timestamp
                               "I, 5,0,0,0,0,0,1\n" +                  // not a timestamp
                               "T,1000000,300.0\n" +                   // beyond any IMU's range
                               "A,1000000,0.0000,0.0000,0.0000\n" +    // Euler angles: not read
                               "B,1000000,100.0000,4.1000,0.0000\n" +  // battery: not read
                               kInertialAscii;
    const auto out = decode(text(stream), &d);
    EXPECT_EQ(out.samples.size(), 1u);
    EXPECT_EQ(d->stats().garbage_bytes, 6u);
    EXPECT_EQ(d->stats().frames_bad_length, 4u);
    EXPECT_NE(d->describe().find("2 other x-IMU3 messages"), std::string::npos) << d->describe();
    EXPECT_EQ(d->describe().find("quaternion"), std::string::npos) << "none came";

    // A run of 4096 bytes without LF is garbage up to the next LF; what follows decodes.
    const std::string flood(5000, 'x');
    const auto after = decode(text(flood + "\n" + kInertialAscii), &d);
    EXPECT_EQ(after.samples.size(), 1u);
    EXPECT_EQ(d->stats().garbage_bytes, 5000u);

    Bytes short_binary = kInertialBinary;
    short_binary.erase(short_binary.begin() + 20);  // one byte short
    decode(short_binary, &d);
    EXPECT_EQ(d->stats().frames_bad_length, 1u);
}

TEST(Ximu3, TheTemperatureAndTheFieldGoWithTheNextSampleOnly) {
    const std::string stream = std::string("T,900000,25.5000\n") + kMagnetometerAscii +
                               kInertialAscii + "I,1002500,0.0000,0.0000,0.0000,0.0,0.0,1.0\n";
    const auto out = decode(text(stream));
    ASSERT_EQ(out.samples.size(), 2u);
    EXPECT_DOUBLE_EQ(out.samples[0].sample.temp_C, 25.5);
    EXPECT_DOUBLE_EQ(out.samples[1].sample.temp_C, 25.5);
    EXPECT_GT(out.samples[0].sample.mag_uT.norm(), 0.0);
    EXPECT_EQ(out.samples[1].sample.mag_uT, Vec3::Zero())
        << "a 20 Hz field is no reading of this sample";
    EXPECT_FALSE(out.samples[1].reference);
}

// L (linear acceleration) and E (earth acceleration) start with the same quaternion: one
// reference for the sample, not three.
TEST(Ximu3, LinearAndEarthAccelerationCarryTheQuaternionOnce) {
    const auto out =
        decode(text(kInertialAscii + "L,1000000,1.0000,0.0000,0.0000,0.0000,0.1,0.2,0.3\n" +
                    kQuaternionAscii + "E,1000000,1.0000,0.0000,0.0000,0.0000,0.1,0.2,0.3\n"));
    ASSERT_EQ(out.samples.size(), 1u);
    ASSERT_TRUE(out.samples[0].reference);
    EXPECT_LT(out.samples[0].reference->angularDistance(Quat(0.0, 1.0, 0.0, 0.0)), 1e-9);
    EXPECT_TRUE(out.references.empty());
}

// Inertial messages at 400 Hz, quaternions at 100 Hz stamped off the samples' instants (a
// device whose message rates differ): each goes with the sample nearer than half a step, before
// or after it, whichever order the messages come in.
TEST(Ximu3, AQuaternionGoesWithTheSampleAtItsInstant) {
    std::string stream;
    const auto inertial = [&](long us) {
        stream += "I," + std::to_string(us) + ",0.0000,0.0000,0.0000,0.0000,0.0000,1.0000\n";
    };
    const auto quaternion = [&](long us) {
        stream += "Q," + std::to_string(us) + ",1.0000,0.0000,0.0000,0.0000\n";
    };
    inertial(1000000);
    inertial(1002500);
    quaternion(1003000);  // 0.5 ms after the second sample: its
    inertial(1005000);
    quaternion(1006500);  // 1 ms before the fourth, which has not come yet: the fourth's
    inertial(1007500);
    quaternion(1010000);  // before its own sample, the same timestamp: the fifth's
    inertial(1010000);
    quaternion(1011250);  // half way: no sample's
    inertial(1012500);
    const auto out = decode(text(stream));
    ASSERT_EQ(out.samples.size(), 6u);
    const bool expected[6] = {false, true, false, true, true, false};
    for (int k = 0; k < 6; ++k)
        EXPECT_EQ(out.samples[k].reference.has_value(), expected[k]) << "sample " << k;
    ASSERT_EQ(out.references.size(), 1u);
    EXPECT_DOUBLE_EQ(out.references[0].board_time_s, 1.01125);
}

TEST(Ximu3, AQuaternionAtAnotherTimeIsAReferenceOfItsOwn) {
    const auto out = decode(text(kInertialAscii + "Q,1001250,1.0000,0.0000,0.0000,0.0000\n"));
    ASSERT_EQ(out.samples.size(), 1u);
    EXPECT_FALSE(out.samples[0].reference);
    ASSERT_EQ(out.references.size(), 1u);
    EXPECT_DOUBLE_EQ(out.references[0].board_time_s, 1.00125);
    // A damaged quaternion (far from unit length) is malformed.
    std::unique_ptr<Decoder> d;
    decode(text("Q,1000000,1.5000,0.0000,0.0000,0.0000\n"), &d);
    EXPECT_EQ(d->stats().frames_bad_length, 1u);
}

TEST(Ximu3, NotificationsAreMessagesAndThePingGivesTheIdentity) {
    std::unique_ptr<Decoder> d;
    const auto out =
        decode(text("N,1000000,Something happened.\n"
                    "{\"ping\":{\"interface\":\"USB\",\"name\":\"x-IMU3\",\"sn\":\"01234567\"}}\n"),
               &d);
    ASSERT_EQ(out.messages.size(), 2u);
    EXPECT_EQ(out.messages[0], "x-IMU3 notification: Something happened.");
    EXPECT_EQ(d->deviceIdentity(), "ximu3:01234567");
    // Binary: 0xC6 ('F' + 0x80), the timestamp, the text.
    Bytes error = {0xC6, 0x40, 0x42, 0x0F, 0x00, 0x00, 0x00, 0x00, 0x00};
    for (const char c : std::string("Low battery")) error.push_back(static_cast<std::uint8_t>(c));
    error.push_back(0x0A);
    const auto binary = decode(error);
    ASSERT_EQ(binary.messages.size(), 1u);
    EXPECT_EQ(binary.messages[0], "x-IMU3 error: Low battery");
    // Other JSON replies are counted, not passed on: a board that prints JSON lines is not
    // taken for an x-IMU3 by them; a '{' line that is no object is garbage.
    const auto replies =
        decode(text("{\"device_name\":\"x-IMU3\"}\n{\"apply\":null}\n{oops\n"), &d);
    EXPECT_TRUE(replies.messages.empty());
    EXPECT_EQ(d->stats().frames_accepted, 2u);
    EXPECT_EQ(d->stats().garbage_bytes, 6u);
    EXPECT_FALSE(detectProtocol(text("{\"a\":1}\n{\"b\":2}\n{\"c\":3}\n")).has_value());
    decode(text("{\"serial_number\":\"65C7-A33B\"}\n"), &d);
    EXPECT_EQ(d->deviceIdentity(), "ximu3:65C7-A33B");
    decode(text("{\"ping\":{\"sn\":\"01 23;45\"}}\n"), &d);
    EXPECT_EQ(d->deviceIdentity(), "") << "not an identity's characters";
    // What the simulated board sends with --serial-number.
    WireSample w;
    w.serial_number = "1A2B";
    w.sample.acc_mps2 = Vec3(0.0, 0.0, 9.8);
    const auto out2 = decode(encodeSample("ximu3", w), &d);
    EXPECT_EQ(out2.samples.size(), 1u);
    EXPECT_EQ(d->deviceIdentity(), "ximu3:1A2B");
}

TEST(Ximu3, AsciiAndBinaryStreamsAreDetected) {
    std::string ascii;
    for (int k = 0; k < 5; ++k)
        ascii += "I," + std::to_string(1000000 + 2500 * k) +
                 ",0.1000,-0.2000,0.0500,0.0100,0.0200,0.9990\n";
    EXPECT_EQ(detectProtocol(text(ascii)), std::string("ximu3"));
    Bytes binary;
    for (int k = 0; k < 5; ++k) {
        WireSample w;
        w.sample.t_s = 0.0025 * k;
        w.sample.acc_mps2 = Vec3(0.1, 0.2, 9.8);
        w.sample.mag_uT = Vec3(20.0, 0.0, 40.0);
        binary = binary + encodeSample("ximu3", w);
    }
    EXPECT_EQ(detectProtocol(binary), std::string("ximu3"));
}
