// SPDX-License-Identifier: GPL-3.0-or-later
// MAVLink as autopilots send it (issue 14, point 1), each case as it was measured:
// - two systems on one link were merged into one session (a 20 s run became 461,432 s);
// - every frame of a message the decoder does not know counted as a lost sample (2136 "lost"
//   in a 20 s stream where nothing was lost);
// - the reference was attached per read batch (up to 59 ms early after a 69 ms gap);
// - the sample message was whichever IMU message first arrived intact;
// - with 1 % dropped bytes, intact RAW_IMU frames were eaten by the length skip of a damaged
//   frame whose id looked unknown.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <string>

#include "imuwb/device/link_pipeline.h"
#include "imuwb/protocol/decoder.h"
#include "imuwb/protocol/mavlink.h"

using namespace imuwb;
using namespace imuwb::protocol;
namespace mv = imuwb::protocol::mavlink;

namespace {

using Bytes = std::vector<std::uint8_t>;

// A board turning about the vertical at 1 rad/s: yaw = t (wrapped).
double trueYaw(double t_s) { return std::remainder(t_s, 2.0 * std::numbers::pi); }

struct Sender {
    std::uint8_t system = 1, component = 1, sequence = 0;
    Bytes frame(std::uint32_t message, std::vector<std::uint8_t> payload) {
        mv::Frame f;
        f.system = system;
        f.component = component;
        f.sequence = sequence++;
        f.message = message;
        f.payload = std::move(payload);
        return mv::encode(f);
    }
    // RAW_IMU at time t [s since boot]; `marker` in xacc tells the senders apart.
    Bytes rawImu(double t_s, std::int16_t marker = 0) {
        std::vector<std::uint8_t> p(29, 0);
        mv::putU64(p, 0, static_cast<std::uint64_t>(std::llround(t_s * 1e6)));
        mv::putI16(p, 8, marker);
        mv::putI16(p, 12, -1000);
        return frame(mv::kRawImu, p);
    }
    // HIGHRES_IMU at time t; `mag_gauss` in the field, `fields_updated` as the sender sets it.
    Bytes highresImu(double t_s, float mag_gauss = 0.0f, std::uint16_t fields_updated = 0) {
        std::vector<std::uint8_t> p(63, 0);
        mv::putU64(p, 0, static_cast<std::uint64_t>(std::llround(t_s * 1e6)));
        mv::putF32(p, 16, -9.80665f);
        mv::putF32(p, 32, mag_gauss);
        mv::putU16(p, 60, fields_updated);
        return frame(mv::kHighresImu, p);
    }
    Bytes attitude(double t_s, double yaw_rad) {
        std::vector<std::uint8_t> p(28, 0);
        mv::putU32(p, 0, static_cast<std::uint32_t>(std::llround(t_s * 1e3)));
        mv::putF32(p, 12, static_cast<float>(yaw_rad));
        return frame(mv::kAttitude, p);
    }
    // A message this build does not know (v2, id 253 STATUSTEXT-like), its CRC unverifiable.
    Bytes unknown(std::size_t length) {
        Bytes f = {
            0xFD, static_cast<std::uint8_t>(length), 0, 0, sequence++, system, component, 253, 0,
            0};
        for (std::size_t i = 0; i < length; ++i)
            f.push_back(static_cast<std::uint8_t>('a' + i % 26));
        f.push_back(0x55);
        f.push_back(0xAA);
        return f;
    }
};

void append(Bytes& to, const Bytes& frame) { to.insert(to.end(), frame.begin(), frame.end()); }

DecodedBatch decodeAll(const Bytes& bytes, const DecoderOptions& options = {},
                       Decoder** keep = nullptr) {
    static std::unique_ptr<Decoder> decoder;
    decoder = makeDecoder("mavlink", options);
    DecodedBatch out;
    decoder->feed(bytes, out);
    decoder->finish(out);
    if (keep) *keep = decoder.get();
    return out;
}

}  // namespace

TEST(MavlinkStreams, TwoSystemsOnOneLinkGiveTwoSources) {
    Sender autopilot{1, 1}, other{2, 1};
    Bytes bytes;
    for (int i = 0; i < 2000; ++i) {  // 20 s at 100 Hz each, the other's clock far ahead
        const double t = 10.0 + 0.01 * i;
        append(bytes, autopilot.rawImu(t, 111));
        append(bytes, other.rawImu(461000.0 + t, 222));
        if (i % 4 == 0) {
            append(bytes, autopilot.attitude(t, 0.5));
            append(bytes, other.attitude(461000.0 + t, -1.0));
        }
    }
    Decoder* d = nullptr;
    DecodedBatch first = decodeAll(bytes, {}, &d);
    ASSERT_EQ(first.samples.size(), 2000u);
    for (const DecodedSample& s : first.samples) {
        ASSERT_NEAR(s.sample.acc_mps2.x(), 111 * kStandardGravity_mps2 / 1000.0, 1e-9);
        if (s.reference) {
            ASSERT_NEAR(eulerFromQuat(*s.reference).yaw_rad, 0.5, 1e-6);
        }
    }
    EXPECT_NEAR(first.samples.back().sample.t_s - first.samples.front().sample.t_s, 19.99, 1e-6);
    EXPECT_EQ(d->stats().samples_lost, 0u);
    EXPECT_NE(d->describe().find("system 2"), std::string::npos) << d->describe();

    DecoderOptions second_system;
    second_system.mavlink_system = 2;
    DecodedBatch second = decodeAll(bytes, second_system, &d);
    ASSERT_EQ(second.samples.size(), 2000u);
    EXPECT_NEAR(second.samples[0].sample.acc_mps2.x(), 222 * kStandardGravity_mps2 / 1000.0, 1e-9);
    ASSERT_TRUE(second.samples[100].reference.has_value());
    EXPECT_NEAR(eulerFromQuat(*second.samples[100].reference).yaw_rad, -1.0, 1e-6);
}

TEST(MavlinkStreams, UnknownMessagesAreNotLostSamples) {
    Sender autopilot;
    Bytes bytes;
    for (int i = 0; i < 2000; ++i) {
        append(bytes, autopilot.rawImu(0.01 * i));
        append(bytes, autopilot.unknown(9 + i % 40));
        if (i % 3 == 0) append(bytes, autopilot.unknown(50));
    }
    Decoder* d = nullptr;
    const DecodedBatch out = decodeAll(bytes, {}, &d);
    EXPECT_EQ(out.samples.size(), 2000u);
    EXPECT_EQ(d->stats().samples_lost, 0u);
    EXPECT_EQ(d->stats().link_frames_lost, 0u);

    // 52 RAW_IMU frames dropped on the way: 52 lost, however many other frames there are.
    Bytes dropped;
    Sender again;
    for (int i = 0; i < 2000; ++i) {
        const Bytes f = again.rawImu(0.01 * i);
        if (i % 37 != 5 || i > 37 * 52) append(dropped, f);
        append(dropped, again.unknown(20));
    }
    decodeAll(dropped, {}, &d);
    EXPECT_EQ(d->stats().samples_lost, 52u);
}

// IMU at 100 Hz, ATTITUDE at 25 Hz, and all of it read in one batch after a long gap: each
// sample's reference is the autopilot's attitude at the sample's own time, within 1 ms.
TEST(MavlinkStreams, TheReferenceIsTakenAtTheSamplesOwnTime) {
    Sender autopilot;
    Bytes bytes;
    for (int i = 0; i < 1000; ++i) {
        const double t = 5.0 + 0.01 * i;
        append(bytes, autopilot.rawImu(t));
        if (i % 4 == 2) append(bytes, autopilot.attitude(t - 0.007, trueYaw(t - 0.007)));
    }
    device::LinkPipeline pipeline("mavlink", protocol::DecoderOptions{}, false);
    std::vector<device::StampedSample> out;
    pipeline.feed(0, bytes, out);
    pipeline.finish(out);
    ASSERT_EQ(out.size(), 1000u);
    double worst_ms = 0.0;
    std::size_t with_reference = 0;
    for (std::size_t i = 0; i < out.size(); ++i) {
        if (!out[i].reference) continue;
        ++with_reference;
        const double t = 5.0 + 0.01 * static_cast<double>(i);
        const double error = std::abs(std::remainder(
            eulerFromQuat(*out[i].reference).yaw_rad - trueYaw(t), 2.0 * std::numbers::pi));
        // At 1 rad/s, 1 mrad of yaw is 1 ms.
        if (i < 990) worst_ms = std::max(worst_ms, error * 1e3);
    }
    EXPECT_GE(with_reference, 995u);
    EXPECT_LE(worst_ms, 1.0);
}

// Measured: when the autopilot rebooted, the samples from before it still waiting for their
// next reference were given the new boot's first one (yaw 5.00 rad instead of 4.95-4.99); a
// reboot restarts the attitude anywhere. A sample's reference comes from its own boot's.
TEST(MavlinkStreams, AReferenceIsNeverTakenAcrossAReboot) {
    Sender autopilot;
    Bytes bytes;
    auto stream = [&](double from_s, int samples, double yaw_offset) {
        for (int i = 0; i < samples; ++i) {
            const double t = from_s + 0.005 * i;
            append(bytes, autopilot.rawImu(t));
            if (i % 4 == 3) append(bytes, autopilot.attitude(t, trueYaw(t) + yaw_offset));
        }
    };
    stream(5.0, 502, 0.0);  // the last reference at sample 499, then two samples
    stream(1.0, 400, 2.0);  // after the reboot: its clock from 1 s, its attitude elsewhere
    device::LinkPipeline pipeline("mavlink", protocol::DecoderOptions{}, false);
    std::vector<device::StampedSample> out;
    pipeline.feed(0, bytes, out);
    pipeline.finish(out);
    ASSERT_EQ(out.size(), 902u);
    std::size_t with_reference = 0;
    for (std::size_t i = 0; i < out.size(); ++i) {
        if (!out[i].reference) continue;
        ++with_reference;
        const bool before = i < 502;
        const double t = before ? 5.0 + 0.005 * static_cast<double>(i)
                                : 1.0 + 0.005 * static_cast<double>(i - 502);
        const double error = std::abs(std::remainder(
            eulerFromQuat(*out[i].reference).yaw_rad - trueYaw(t) - (before ? 0.0 : 2.0),
            2.0 * std::numbers::pi));
        EXPECT_LT(error, 0.02) << "sample " << i;
    }
    // All but the two after the old boot's last reference and the few before the new boot's
    // first.
    EXPECT_GE(with_reference, 890u);
}

TEST(MavlinkStreams, TheSampleMessageIsChosenOnceByTheStatedRule) {
    Sender autopilot;
    Bytes bytes;
    for (int i = 0; i < 500; ++i) {
        const double t = 0.02 * i;
        append(bytes, autopilot.rawImu(t));
        Bytes highres = autopilot.highresImu(t + 0.001);
        if (i < 5) highres[20] ^= 0x40;  // the first HIGHRES_IMU frames arrive damaged
        append(bytes, highres);
    }
    Decoder* d = nullptr;
    DecodedBatch out = decodeAll(bytes, {}, &d);
    EXPECT_EQ(out.samples.size(), 495u);  // HIGHRES_IMU, never RAW_IMU, never both
    for (const DecodedSample& s : out.samples)
        ASSERT_NEAR(std::fmod(s.sample.t_s * 1000.0, 20.0), 1.0, 1e-6);
    EXPECT_NE(d->describe().find("HIGHRES_IMU"), std::string::npos);

    DecoderOptions raw;
    raw.mavlink_imu = "RAW_IMU";
    out = decodeAll(bytes, raw, &d);
    EXPECT_EQ(out.samples.size(), 500u);
    DecoderOptions bad;
    bad.mavlink_imu = "GPS_RAW_INT";
    EXPECT_THROW(makeDecoder("mavlink", bad), std::invalid_argument);
    bad = {};
    bad.mavlink_system = 0;
    EXPECT_THROW(makeDecoder("mavlink", bad), std::invalid_argument);
}

// 1 % of the bytes dropped in a RAW_IMU + HIGHRES_IMU stream read for its RAW_IMU: at least
// 99 % of the RAW_IMU frames that arrived whole decode.
TEST(MavlinkStreams, DroppedBytesDoNotEatTheFramesAfterThem) {
    Sender autopilot;
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    Bytes bytes;
    std::size_t intact_raw = 0;
    for (int i = 0; i < 5000; ++i) {
        for (const Bytes& f : {autopilot.rawImu(0.01 * i), autopilot.highresImu(0.01 * i + 0.005),
                               autopilot.unknown(30)}) {
            bool whole = true;
            for (std::uint8_t b : f) {
                if (u(rng) < 0.01) {
                    whole = false;
                    continue;
                }
                bytes.push_back(b);
            }
            intact_raw += whole && f[7] == mv::kRawImu;
        }
    }
    DecoderOptions raw;
    raw.mavlink_imu = "RAW_IMU";
    const DecodedBatch out = decodeAll(bytes, raw);
    EXPECT_GE(static_cast<double>(out.samples.size()), 0.99 * static_cast<double>(intact_raw))
        << out.samples.size() << " of " << intact_raw;
}

// Measured: 167 frames with damaged signatures were accepted; signing was never verified.
namespace {

// A signed v2 RAW_IMU frame made by node-mavlink 2.3.0 (an independent implementation, npm):
// key = SHA-256("imu workbench test key"), link 3, sequence 42, time_usec 1.5 s, xacc 12 mG,
// yacc -34, zacc -1000, gyro 5/-6/7 mrad/s, mag 250/-120/400 mgauss, temperature 25.12 degC.
constexpr const char* kNodeMavlinkKey =
    "bc5634be6028f3a41d1026bdfdf7f444b1bf7d4788eab24d611a821f5ceac327";
constexpr const char* kNodeMavlinkFrame =
    "fd1d01002a01011b000060e31600000000000c00deff18fc0500faff0700fa0088ff900100d009b58b0300b0174d"
    "761f1a16390ee335";

Bytes fromHex(const std::string& hex) {
    Bytes out;
    for (std::size_t i = 0; i + 1 < hex.size(); i += 2)
        out.push_back(static_cast<std::uint8_t>(std::stoi(hex.substr(i, 2), nullptr, 16)));
    return out;
}

}  // namespace

TEST(MavlinkSigning, AgreesWithAnIndependentImplementation) {
    const auto key = mv::parseSigningKey(kNodeMavlinkKey);
    ASSERT_TRUE(key);
    EXPECT_EQ(*key, mv::signingKeyFromPassphrase("imu workbench test key"));
    const Bytes frame = fromHex(kNodeMavlinkFrame);
    // Our signer gives the same bytes from the unsigned frame, link id and timestamp.
    Bytes unsigned_frame(frame.begin(), frame.end() - 15);
    unsigned_frame[2] = 0;
    std::vector<std::uint8_t> p(29, 0);
    std::copy(frame.begin() + 10, frame.end() - 15, p.begin());
    mv::Frame f;
    f.sequence = 42;
    f.message = mv::kRawImu;
    f.payload = p;
    std::uint64_t timestamp = 0;
    for (int i = 5; i >= 0; --i) timestamp = timestamp << 8 | frame[frame.size() - 12 + i];
    EXPECT_EQ(mv::sign(mv::encode(f), *key, 3, timestamp), frame);

    DecoderOptions with_key;
    with_key.mavlink_key = kNodeMavlinkKey;
    Decoder* d = nullptr;
    DecodedBatch out = decodeAll(frame, with_key, &d);
    ASSERT_EQ(out.samples.size(), 1u);
    EXPECT_NEAR(out.samples[0].sample.acc_mps2.x(), 12 * kStandardGravity_mps2 / 1000.0, 1e-9);
    EXPECT_NEAR(out.samples[0].sample.temp_C, 25.12, 1e-9);
    EXPECT_EQ(d->stats().signatures_verified, 1u);
    EXPECT_EQ(d->stats().signatures_unverified, 0u);

    DecoderOptions other_key;
    other_key.mavlink_key = std::string(64, '7');
    out = decodeAll(frame, other_key, &d);
    EXPECT_TRUE(out.samples.empty());
    EXPECT_EQ(d->stats().signatures_bad, 1u);
    EXPECT_EQ(d->stats().rejected(), 1u);
}

TEST(MavlinkSigning, WithAKeyOnlyAuthenticFramesAreTaken) {
    const mv::SigningKey key = mv::signingKeyFromPassphrase("bench");
    Sender autopilot{1, 1}, intruder{1, 1};
    Bytes bytes;
    std::uint64_t timestamp = 1'000'000;
    int authentic = 0, damaged = 0, replayed = 0, unsigned_frames = 0;
    Bytes previous;
    for (int i = 0; i < 400; ++i) {
        const double t = 1.0 + 0.01 * i;
        Bytes frame = mv::sign(autopilot.rawImu(t, 111), key, 0, timestamp++);
        if (i % 37 == 5) {
            frame[frame.size() - 1 - i % 6] ^= 0x10;  // the signature, outside the CRC
            ++damaged;
        } else {
            ++authentic;
        }
        append(bytes, frame);
        if (i % 53 == 7 && !previous.empty()) {
            append(bytes, previous);  // a recorded frame sent again
            ++replayed;
        }
        if (i % 41 == 3) {
            append(bytes, intruder.rawImu(t + 0.005, 222));  // unsigned, same ids
            ++unsigned_frames;
        }
        previous = frame;
    }
    DecoderOptions options;
    options.mavlink_key = std::string(64, '0');
    for (std::size_t i = 0; i < key.size(); ++i) {
        static const char* digits = "0123456789abcdef";
        options.mavlink_key[2 * i] = digits[key[i] >> 4];
        options.mavlink_key[2 * i + 1] = digits[key[i] & 15];
    }
    Decoder* d = nullptr;
    DecodedBatch out = decodeAll(bytes, options, &d);
    EXPECT_EQ(static_cast<int>(out.samples.size()), authentic);
    for (const DecodedSample& s : out.samples)
        ASSERT_NEAR(s.sample.acc_mps2.x(), 111 * kStandardGravity_mps2 / 1000.0, 1e-9);
    EXPECT_EQ(static_cast<int>(d->stats().signatures_verified), authentic);
    EXPECT_EQ(static_cast<int>(d->stats().signatures_bad), damaged);
    EXPECT_EQ(static_cast<int>(d->stats().signatures_replayed), replayed);
    EXPECT_EQ(static_cast<int>(d->stats().frames_unsigned), unsigned_frames);
    EXPECT_EQ(d->stats().garbage_bytes, 0u);
    EXPECT_NE(d->describe().find("signatures verified"), std::string::npos);

    // Without the key every intact frame is taken, and said to be unverified.
    out = decodeAll(bytes, {}, &d);
    EXPECT_EQ(static_cast<int>(out.samples.size()),
              authentic + damaged + replayed + unsigned_frames);
    EXPECT_EQ(static_cast<int>(d->stats().signatures_unverified), authentic + damaged + replayed);

    DecoderOptions bad;
    bad.mavlink_key = "12ab";
    EXPECT_THROW(makeDecoder("mavlink", bad), std::invalid_argument);
    bad.mavlink_key = std::string(63, 'a') + "g";
    EXPECT_THROW(makeDecoder("mavlink", bad), std::invalid_argument);
}

// PX4 sends HIGHRES_IMU at the IMU's rate and its magnetometer slower: the fields it did not
// update since the last message repeat the old value, and fields_updated (bits 6-8: xmag, ymag,
// zmag) says so. Measured: the decoder passed the repeated field as a new reading (a stale one
// while the board turns). Now it is no reading (zero, imu_sample.h); a sender that leaves the
// whole bitmap at 0 does not use it, and its field is taken as it comes.
TEST(MavlinkStreams, AMagnetometerFieldThatWasNotUpdatedIsNoReading) {
    Sender autopilot;
    Bytes bytes;
    constexpr std::uint16_t kAccGyro = 0x3F, kMag = 0x1C0;
    for (int i = 0; i < 100; ++i) {
        const bool fresh = i % 4 == 0;  // the magnetometer at a quarter of the IMU's rate
        append(bytes, autopilot.highresImu(0.01 * i, 0.2f + 0.001f * (i / 4),
                                           fresh ? kAccGyro | kMag : kAccGyro));
    }
    const DecodedBatch out = decodeAll(bytes);
    ASSERT_EQ(out.samples.size(), 100u);
    std::size_t readings = 0;
    for (std::size_t i = 0; i < out.samples.size(); ++i) {
        const double x = out.samples[i].sample.mag_uT.x();
        if (i % 4 == 0) {
            EXPECT_NEAR(x, 100.0 * (0.2 + 0.001 * (i / 4)), 1e-4) << i;
            ++readings;
        } else {
            EXPECT_EQ(out.samples[i].sample.mag_uT, Vec3::Zero()) << i;
        }
    }
    EXPECT_EQ(readings, 25u);
    Sender unflagged;
    Bytes plain;
    for (int i = 0; i < 10; ++i) append(plain, unflagged.highresImu(0.01 * i, 0.3f, 0));
    for (const auto& d : decodeAll(plain).samples) EXPECT_NEAR(d.sample.mag_uT.x(), 30.0, 1e-4);
}

// The board's identity from the stream (issue 16: a serial number where the protocol carries
// one): AUTOPILOT_VERSION's uid, or its uid2 when that is not zero; only the session's vehicle's.
TEST(MavlinkStreams, AutopilotVersionGivesTheBoardsIdentity) {
    Sender board, other;
    other.system = 7;
    auto version = [](Sender& s, std::uint64_t uid, const Bytes& uid2) {
        std::vector<std::uint8_t> p(78, 0);
        mv::putU64(p, 8, uid);
        std::copy(uid2.begin(), uid2.end(), p.begin() + 60);
        return s.frame(mv::kAutopilotVersion, p);
    };
    Bytes bytes;
    for (int i = 0; i < 20; ++i) append(bytes, board.rawImu(0.01 * i));
    append(bytes, version(other, 0x1111111111111111ULL, {}));
    Decoder* d = nullptr;
    decodeAll(bytes, {}, &d);
    EXPECT_EQ(d->deviceIdentity(), "") << "another vehicle's version is not the board's";
    append(bytes, version(board, 0x0123456789abcdefULL, {}));
    decodeAll(bytes, {}, &d);
    EXPECT_EQ(d->deviceIdentity(), "mavlink-uid:0123456789abcdef");
    Bytes uid2(18, 0);
    uid2[0] = 0x32;
    uid2[17] = 0xA5;
    append(bytes, version(board, 0x0123456789abcdefULL, uid2));
    decodeAll(bytes, {}, &d);
    EXPECT_EQ(d->deviceIdentity(), "mavlink-uid2:32" + std::string(32, '0') + "a5");
    // A MAVLink 1 frame has no uid2: the uid.
    mv::Frame v1;
    v1.version = 1;
    v1.message = mv::kAutopilotVersion;
    v1.payload.assign(60, 0);
    mv::putU64(v1.payload, 8, 42);
    Bytes v1_bytes;
    for (int i = 0; i < 20; ++i) append(v1_bytes, board.rawImu(0.01 * i));
    append(v1_bytes, mv::encode(v1));
    decodeAll(v1_bytes, {}, &d);
    EXPECT_EQ(d->deviceIdentity(), "mavlink-uid:000000000000002a");
}

// A new user's walk: an ArduPilot board's MAVLink stream calibrated in the wizard and exported
// as COMPASS_OFS_*: ArduPilot's RAW_IMU is corrected by its stored calibration, so the fit was
// a residual, and written to the board it replaced the calibration. The source's own HEARTBEAT
// says whose stream it is; other senders' say nothing of it.
TEST(MavlinkStreams, TheSourcesHeartbeatSaysItsReadingsAreCorrected) {
    auto heartbeat = [](Sender& s, std::uint8_t autopilot) {
        std::vector<std::uint8_t> p(9, 0);
        p[4] = 2;  // MAV_TYPE_QUADROTOR, after custom_mode (uint32)
        p[5] = autopilot;
        p[8] = 3;
        return s.frame(mv::kHeartbeat, p);
    };
    Sender board, companion, ground;
    companion.component = 191;
    ground.system = 255;
    ground.component = 190;
    Bytes bytes;
    append(bytes, heartbeat(ground, 8));     // MAV_AUTOPILOT_INVALID: a ground station
    append(bytes, heartbeat(companion, 3));  // another component of the vehicle
    for (int i = 0; i < 60; ++i) append(bytes, board.rawImu(0.01 * i));
    Decoder* d = nullptr;
    decodeAll(bytes, {}, &d);
    EXPECT_EQ(d->readingsCorrectedBy(), "");
    Bytes generic = bytes;
    append(generic, heartbeat(board, 0));  // MAV_AUTOPILOT_GENERIC: a board's own firmware
    decodeAll(generic, {}, &d);
    EXPECT_EQ(d->readingsCorrectedBy(), "");
    for (const auto& [autopilot, name] : {std::pair{3, "ArduPilot"}, std::pair{12, "PX4"}}) {
        Bytes with = bytes;
        append(with, heartbeat(board, static_cast<std::uint8_t>(autopilot)));
        decodeAll(with, {}, &d);
        EXPECT_EQ(d->readingsCorrectedBy(), std::string(kAutopilotCalibration) + ": " + name +
                                                " streams its sensors corrected");
    }
    // The source's HEARTBEAT before its first IMU frame (autopilots send it from boot on).
    Bytes first;
    append(first, heartbeat(board, mv::kAutopilotPx4));
    for (int i = 0; i < 60; ++i) append(first, board.rawImu(0.01 * i));
    decodeAll(first, {}, &d);
    EXPECT_NE(d->readingsCorrectedBy().find("PX4"), std::string::npos);
    // Through the pipeline, as the recorder and the wizard read it.
    Bytes ardupilot = bytes;
    append(ardupilot, heartbeat(board, 3));
    device::LinkPipeline pipeline("mavlink", DecoderOptions{}, false);
    std::vector<device::StampedSample> out;
    pipeline.feed(0, ardupilot, out);
    EXPECT_NE(pipeline.readingsCorrectedBy().find("ArduPilot"), std::string::npos);
    EXPECT_EQ(pipeline.statistics().readings_corrected_by, pipeline.readingsCorrectedBy());
}

// PARAM_VALUE is kept for the source's own sender, the last value of each name, and a stream of
// ever new names holds at most 10 000 of them.
TEST(MavlinkStreams, ParametersAreTheSourcesAndBounded) {
    auto parameter = [](Sender& s, const std::string& name, float value) {
        std::vector<std::uint8_t> p(25, 0);
        mv::putF32(p, 0, value);
        std::copy(name.begin(), name.end(), p.begin() + 8);
        p[24] = 9;  // MAV_PARAM_TYPE_REAL32
        return s.frame(mv::kParamValue, p);
    };
    Sender board, other;
    other.system = 2;
    Bytes bytes;
    append(bytes, parameter(board, "COMPASS_OFS_X", 10.0f));
    append(bytes, parameter(other, "COMPASS_OFS_X", 99.0f));
    append(bytes, parameter(board, "COMPASS_OFS_X", 50.0f));
    for (int i = 0; i < 60; ++i) append(bytes, board.rawImu(0.01 * i));
    for (int i = 0; i < 10050; ++i) append(bytes, parameter(board, "P" + std::to_string(i), 1.0f));
    append(bytes, parameter(board, "COMPASS_OFS_X", 51.0f));
    Decoder* d = nullptr;
    decodeAll(bytes, {}, &d);
    const std::vector<StreamParameter> p = d->parameters();
    EXPECT_EQ(p.size(), 10000u);
    const auto ofs = std::find_if(
        p.begin(), p.end(), [](const StreamParameter& q) { return q.name == "COMPASS_OFS_X"; });
    ASSERT_NE(ofs, p.end());
    EXPECT_EQ(ofs->value, 51.0);
    EXPECT_FALSE(ofs->integer);
}
