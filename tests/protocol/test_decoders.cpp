// SPDX-License-Identifier: GPL-3.0-or-later
// Every decoder against the encoders: round trip, byte-at-a-time, garbage, corruption,
// sequence gaps, and each format's own cases.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "imuwb/protocol/decoder.h"
#include "imuwb/protocol/encoder.h"
#include "imuwb/protocol/mavlink.h"
#include "imuwb/sim/simulator.h"

using namespace imuwb;
using namespace imuwb::protocol;

namespace {

using Bytes = std::vector<std::uint8_t>;

std::vector<WireSample> simulatedStream(std::size_t n, bool with_reference) {
    sim::SimulationSpec spec;
    spec.scenario = "tumble";
    spec.duration_s = static_cast<double>(n - 1) / 100.0;
    const auto sim = sim::simulate(spec);
    std::vector<WireSample> out;
    for (std::size_t i = 0; i < sim.session.samples.size(); ++i) {
        WireSample w;
        w.sample = sim.session.samples[i];
        w.sequence = static_cast<std::uint32_t>(i);
        if (with_reference) w.reference = sim.session.truth[i];
        out.push_back(w);
    }
    return out;
}

// Encoded frames, one per sample (a MAVLink "frame" may be several messages).
std::vector<Bytes> encodeAll(const std::string& format, const std::vector<WireSample>& stream) {
    std::vector<Bytes> frames;
    for (const WireSample& w : stream) frames.push_back(encodeSample(format, w));
    return frames;
}

Bytes concat(const std::vector<Bytes>& frames) {
    Bytes all;
    for (const Bytes& f : frames) all.insert(all.end(), f.begin(), f.end());
    return all;
}

DecodedBatch decodeAll(Decoder& d, const Bytes& bytes, std::size_t chunk = 0) {
    DecodedBatch out;
    if (chunk == 0) {
        d.feed(bytes, out);
    } else {
        for (std::size_t i = 0; i < bytes.size(); i += chunk)
            d.feed(std::span(bytes).subspan(i, std::min(chunk, bytes.size() - i)), out);
    }
    d.finish(out);  // the end of the stream: what a decoder held (decoder.h)
    return out;
}

// How close a decoded sample must be to the original: float32 on the wire for native and
// MAVLink, 9 digits for ascii, MotionCal's integer counts.
struct Tolerance {
    double acc, gyro, mag;
};
Tolerance toleranceOf(const std::string& format) {
    if (format == "motioncal") return {kStandardGravity_mps2 / 8192.0, 0.0011, 0.051};
    // VectorNav's digits: acc 4 decimals, gyro 6, mag 5 in gauss (1e-3 uT).
    if (format == "vectornav") return {5.1e-5, 5.1e-7, 5.1e-4};
    return {1e-5, 1e-6, 1e-4};
}

bool close(const ImuSample& a, const ImuSample& b, const Tolerance& t) {
    return (a.acc_mps2 - b.acc_mps2).cwiseAbs().maxCoeff() <= t.acc &&
           (a.gyro_radps - b.gyro_radps).cwiseAbs().maxCoeff() <= t.gyro &&
           (a.mag_uT - b.mag_uT).cwiseAbs().maxCoeff() <= t.mag;
}

const std::vector<std::string> kFormats = {"native",    "mavlink", "motioncal", "ascii",
                                           "vectornav", "xsens",   "ximu3"};

}  // namespace

class EveryFormat : public ::testing::TestWithParam<std::string> {};

TEST_P(EveryFormat, RoundTripsWholeAndByteAtATime) {
    const std::string format = GetParam();
    const auto stream = simulatedStream(500, true);
    const Bytes bytes = concat(encodeAll(format, stream));
    for (const std::size_t chunk : {std::size_t{0}, std::size_t{1}, std::size_t{7}}) {
        const auto decoder = makeDecoder(format);
        const DecodedBatch out = decodeAll(*decoder, bytes, chunk);
        ASSERT_EQ(out.samples.size(), stream.size()) << format << " chunk " << chunk;
        for (std::size_t i = 0; i < stream.size(); ++i)
            ASSERT_TRUE(close(out.samples[i].sample, stream[i].sample, toleranceOf(format)))
                << format << " sample " << i;
        EXPECT_EQ(decoder->stats().rejected(), 0u);
        EXPECT_EQ(decoder->stats().garbage_bytes, 0u);
        EXPECT_EQ(decoder->stats().samples_lost, 0u);
    }
}

TEST_P(EveryFormat, ResynchronisesAfterGarbage) {
    const std::string format = GetParam();
    const auto stream = simulatedStream(200, false);
    const auto frames = encodeAll(format, stream);
    std::mt19937 rng(7);
    std::uniform_int_distribution<int> byte(0, 255);
    Bytes bytes;
    for (int i = 0; i < 300; ++i) bytes.push_back(static_cast<std::uint8_t>(byte(rng)));
    // Text formats resynchronise at a line end, the native frame at a zero: end the garbage so.
    bytes.push_back(format == "native" ? 0 : '\n');
    for (std::size_t i = 0; i < frames.size(); ++i) {
        bytes.insert(bytes.end(), frames[i].begin(), frames[i].end());
        if (i == 100)
            for (int k = 0; k < 40; ++k) bytes.push_back(static_cast<std::uint8_t>('A' + k % 26));
        if (i == 100 && format == "native") bytes.push_back(0);
        if (i == 100 && (format == "ascii" || format == "motioncal")) bytes.push_back('\n');
    }
    const auto decoder = makeDecoder(format);
    const DecodedBatch out = decodeAll(*decoder, bytes);
    // Every frame after the garbage decodes; the header line of ascii may be lost with it.
    EXPECT_GE(out.samples.size(), stream.size() - 1) << format;
    EXPECT_GT(decoder->stats().garbage_bytes + decoder->stats().rejected(), 0u);
}

// One byte in a hundred replaced by a random value: no corrupted sample is accepted by the
// formats with a checksum, and at least 95 % of the frames that were not hit still decode.
TEST_P(EveryFormat, SurvivesOneCorruptByteInAHundred) {
    const std::string format = GetParam();
    const auto stream = simulatedStream(3000, false);
    const auto frames = encodeAll(format, stream);
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    std::uniform_int_distribution<int> byte(1, 255);
    Bytes bytes;
    std::vector<bool> intact(frames.size(), true);
    for (std::size_t i = 0; i < frames.size(); ++i)
        for (std::uint8_t b : frames[i]) {
            if (u(rng) < 0.01) {
                b = static_cast<std::uint8_t>(b ^ byte(rng));
                intact[i] = false;
            }
            bytes.push_back(b);
        }
    const auto decoder = makeDecoder(format);
    const DecodedBatch out = decodeAll(*decoder, bytes);
    std::size_t intact_count = 0, intact_decoded = 0, corrupt_accepted = 0;
    for (bool ok : intact) intact_count += ok;
    // Match decoded samples to the stream by their time stamp (every format here sends one;
    // MotionCal does not: it is matched by value).
    std::size_t next = 0;
    for (const DecodedSample& d : out.samples) {
        bool matched = false;
        for (std::size_t j = next; j < stream.size() && j < next + 50; ++j)
            if (close(d.sample, stream[j].sample, toleranceOf(format))) {
                intact_decoded += intact[j];
                next = j + 1;
                matched = true;
                break;
            }
        corrupt_accepted += !matched;
    }
    const double fraction = static_cast<double>(intact_decoded) / static_cast<double>(intact_count);
    std::printf(
        "%s: %zu of %zu frames hit, %.2f %% of the intact decoded, %zu corrupted accepted\n",
        format.c_str(), frames.size() - intact_count, frames.size(), 100.0 * fraction,
        corrupt_accepted);
    EXPECT_GE(fraction, 0.95) << format;
    if (format == "native" || format == "mavlink") {
        EXPECT_EQ(corrupt_accepted, 0u) << format;
    } else if (format == "ximu3") {
        // x-IMU3's binary messages carry no checksum at all: a changed byte inside a float is
        // a changed reading (docs/protocol.md). What can be asked is that nothing intact is
        // decoded wrong: a sample whose time stamp is an intact frame's has that frame's values,
        // or no field where the field's message was lost with the frame before (its LF hit).
        std::size_t intact_wrong = 0, intact_without_field = 0;
        for (const DecodedSample& d : out.samples)
            for (std::size_t j = 0; j < stream.size(); ++j) {
                if (!intact[j] || std::abs(d.sample.t_s - stream[j].sample.t_s) >= 1e-7) continue;
                ImuSample without_field = stream[j].sample;
                without_field.mag_uT.setZero();
                const bool field_lost = close(d.sample, without_field, toleranceOf(format));
                intact_without_field += field_lost;
                intact_wrong +=
                    !field_lost && !close(d.sample, stream[j].sample, toleranceOf(format));
            }
        EXPECT_EQ(intact_wrong, 0u) << format;
        EXPECT_LT(intact_without_field, 0.02 * static_cast<double>(intact_count)) << format;
        std::printf("ximu3: %zu intact samples without their field (its message lost)\n",
                    intact_without_field);
    } else {
        // Text without a checksum cannot see a digit turned into another digit: measured, not
        // zero (docs/protocol.md). VectorNav's XOR and Xsens's sum see every single changed
        // byte, but two in one frame can cancel (1 in 256).
        EXPECT_LT(static_cast<double>(corrupt_accepted), 0.05 * static_cast<double>(frames.size()))
            << format;
    }
    EXPECT_GT(decoder->stats().rejected() + decoder->stats().garbage_bytes, 0u);
}

TEST_P(EveryFormat, IsDetectedFromItsFirstBytes) {
    const std::string format = GetParam();
    const Bytes bytes = concat(encodeAll(format, simulatedStream(20, false)));
    EXPECT_EQ(detectProtocol(bytes), format);
}

INSTANTIATE_TEST_SUITE_P(Formats, EveryFormat, ::testing::ValuesIn(kFormats));

TEST(Detection, NothingInNoise) {
    std::mt19937 rng(3);
    Bytes noise(2000);
    for (auto& b : noise) b = static_cast<std::uint8_t>(rng());
    EXPECT_FALSE(detectProtocol(noise).has_value());
    EXPECT_EQ(makeDecoder("nonsense"), nullptr);
}

TEST(NativeDecoder, CountsSequenceGapsAsLostSamples) {
    const auto stream = simulatedStream(100, false);
    auto frames = encodeAll("native", stream);
    frames.erase(frames.begin() + 40, frames.begin() + 45);
    const auto decoder = makeDecoder("native");
    const DecodedBatch out = decodeAll(*decoder, concat(frames));
    EXPECT_EQ(out.samples.size(), 95u);
    EXPECT_EQ(decoder->stats().samples_lost, 5u);
    EXPECT_EQ(*out.samples[40].sequence, 45u);
}

TEST(NativeDecoder, CarriesTheReferenceQuaternionAndTheBoardClock) {
    const auto stream = simulatedStream(10, true);
    const auto decoder = makeDecoder("native");
    const DecodedBatch out = decodeAll(*decoder, concat(encodeAll("native", stream)));
    ASSERT_EQ(out.samples.size(), 10u);
    ASSERT_TRUE(out.samples[5].reference);
    EXPECT_LT(out.samples[5].reference->angularDistance(*stream[5].reference), 1e-6);
    EXPECT_NEAR(out.samples[5].sample.t_s, stream[5].sample.t_s, 1e-6);
}

TEST(MotionCalDecoder, AcceptsCrLfAndCrlfAndTheCalibrationEcho) {
    const std::string text =
        "Raw:0,0,8192,16,-16,0,250,0,-400\r"
        "Raw:1,2,3,4,5,6,7,8,9\n"
        "Raw:-1,-2,-3,-4,-5,-6,-7,-8,-9\r\n"
        "Cal1:0,0,0,0,0,0,10.5,-3.2,40.0,48.9\r\n"
        "Cal2:1,0,0,0,1,0,0,0,1\r\n"
        "Raw:1,2,three,4,5,6,7,8,9\r\n"
        "Raw:1,2,3\r\n"
        "hello from the sketch\r\n";
    const auto decoder = makeDecoder("motioncal");
    DecodedBatch out;
    decoder->feed(Bytes(text.begin(), text.end()), out);
    ASSERT_EQ(out.samples.size(), 3u);
    EXPECT_NEAR(out.samples[0].sample.acc_mps2.z(), kStandardGravity_mps2, 1e-12);
    EXPECT_NEAR(out.samples[0].sample.gyro_radps.x(), 1.0 * std::numbers::pi / 180.0, 1e-12);
    EXPECT_NEAR(out.samples[0].sample.mag_uT.z(), -40.0, 1e-12);
    EXPECT_TRUE(std::isnan(out.samples[0].sample.t_s));
    ASSERT_EQ(out.messages.size(), 2u);
    EXPECT_EQ(out.messages[0].rfind("Cal1:", 0), 0u);
    EXPECT_EQ(decoder->stats().frames_bad_length, 2u);
    EXPECT_GT(decoder->stats().garbage_bytes, 0u);
}

TEST(AsciiDecoder, ReadsAHeaderWithUnits) {
    const std::string text =
        "time_ms\tax_g\tay_g\taz_g\tgx_dps\tgy_dps\tgz_dps\tmx_gauss\tmy_gauss\tmz_gauss\n"
        "1000\t0\t0\t-1\t90\t0\t0\t0.25\t0\t0.433\n";
    const auto decoder = makeDecoder("ascii");
    DecodedBatch out;
    decoder->feed(Bytes(text.begin(), text.end()), out);
    ASSERT_EQ(out.samples.size(), 1u);
    const ImuSample& s = out.samples[0].sample;
    EXPECT_NEAR(s.t_s, 1.0, 1e-12);
    EXPECT_NEAR(s.acc_mps2.z(), -kStandardGravity_mps2, 1e-12);
    EXPECT_NEAR(s.gyro_radps.x(), std::numbers::pi / 2.0, 1e-12);
    EXPECT_NEAR(s.mag_uT.x(), 25.0, 1e-12);
}

// Issue 13, point 4: a temperature column, by header name or in a mapping (kelvin converted).
TEST(AsciiDecoder, ReadsATemperatureColumn) {
    const std::string text =
        "t,ax,ay,az,gx,gy,gz,mx,my,mz,temp_c\n0.5,0,0,-9.8,0,0,0,20,0,40,31.5\n";
    const auto decoder = makeDecoder("ascii");
    DecodedBatch out;
    decoder->feed(Bytes(text.begin(), text.end()), out);
    decoder->finish(out);  // "t" states no unit: held for the steps that tell it
    ASSERT_EQ(out.samples.size(), 1u);
    EXPECT_NEAR(out.samples[0].sample.temp_C, 31.5, 1e-12);
    const auto mapped = makeDecoder("ascii", "t=0;acc=1,2,3;gyro=4,5,6;mag=7,8,9;temp=10@K");
    DecodedBatch k;
    const std::string line = "0.5,0,0,-9.8,0,0,0,20,0,40,300.15\n";
    mapped->feed(Bytes(line.begin(), line.end()), k);
    mapped->finish(k);
    ASSERT_EQ(k.samples.size(), 1u);
    EXPECT_NEAR(k.samples[0].sample.temp_C, 27.0, 1e-9);
    EXPECT_THROW(makeDecoder("ascii", "acc=1,2,3;gyro=4,5,6;mag=7,8,9;temp=10@F"),
                 std::invalid_argument);
}

TEST(AsciiDecoder, UsesAColumnMappingAndRefusesABadOne) {
    const auto decoder = makeDecoder("ascii", "mag=0,1,2@uT;acc=3,4,5@mg;gyro=6,7,8@deg/s;t=9@us");
    DecodedBatch out;
    const std::string text = "1 2 3 0 0 -1000 0 0 180 2500000\n";
    decoder->feed(Bytes(text.begin(), text.end()), out);
    ASSERT_EQ(out.samples.size(), 1u);
    EXPECT_NEAR(out.samples[0].sample.acc_mps2.z(), -kStandardGravity_mps2, 1e-9);
    EXPECT_NEAR(out.samples[0].sample.gyro_radps.z(), std::numbers::pi, 1e-12);
    EXPECT_NEAR(out.samples[0].sample.t_s, 2.5, 1e-12);
    EXPECT_EQ(out.samples[0].sample.mag_uT, Vec3(1, 2, 3));
    EXPECT_THROW(makeDecoder("ascii", "acc=0,1@g;gyro=2,3,4;mag=5,6,7"), std::invalid_argument);
    EXPECT_THROW(makeDecoder("ascii", "acc=0,1,2@furlongs;gyro=3,4,5;mag=6,7,8"),
                 std::invalid_argument);
}

// Issue 13, point 4: the IMU messages' temperature. RAW_IMU and SCALED_IMU carry it as an
// extension in cdegC (0: not provided), HIGHRES_IMU as a float with bit 12 of fields_updated.
// Issue 13, point 4: the native frame's types 3 and 4 carry the temperature; one outside the
// session model's range is no reading, and the sample stays.
TEST(NativeDecoder, CarriesTheTemperature) {
    WireSample w;
    w.sample.acc_mps2 = Vec3(0, 0, -kStandardGravity_mps2);
    w.sample.temp_C = 36.75;
    Bytes bytes = encodeSample("native", w);
    EXPECT_EQ(bytes.size(), 55u + 2u);
    w.sequence = 1;
    w.reference = Quat::Identity();
    auto more = encodeSample("native", w);
    EXPECT_EQ(more.size(), 71u + 2u);
    bytes.insert(bytes.end(), more.begin(), more.end());
    w.sequence = 2;
    w.sample.temp_C = 400.0;
    more = encodeSample("native", w);
    bytes.insert(bytes.end(), more.begin(), more.end());
    const auto decoder = makeDecoder("native");
    DecodedBatch out;
    decoder->feed(bytes, out);
    ASSERT_EQ(out.samples.size(), 3u);
    EXPECT_NEAR(out.samples[0].sample.temp_C, 36.75, 1e-6);
    EXPECT_NEAR(out.samples[1].sample.temp_C, 36.75, 1e-6);
    ASSERT_TRUE(out.samples[1].reference.has_value());
    EXPECT_FALSE(out.samples[2].sample.hasTemperature());
    EXPECT_EQ(decoder->stats().rejected(), 0u);
}

TEST(Mavlink, ReadsTheImuTemperature) {
    namespace mv = mavlink;
    Bytes bytes;
    mv::Frame raw;
    raw.message = mv::kRawImu;
    mv::putU64(raw.payload, 0, 1000000);
    mv::putI16(raw.payload, 12, -1000);
    raw.payload.resize(29, 0);
    mv::putI16(raw.payload, 27, 3215);  // 32.15 deg C
    auto f = mv::encode(raw);
    bytes.insert(bytes.end(), f.begin(), f.end());
    mv::putU64(raw.payload, 0, 1010000);
    mv::putI16(raw.payload, 27, 0);  // not provided
    f = mv::encode(raw);
    bytes.insert(bytes.end(), f.begin(), f.end());
    const auto decoder = makeDecoder("mavlink");
    DecodedBatch out;
    decoder->feed(bytes, out);
    decoder->finish(out);
    ASSERT_EQ(out.samples.size(), 2u);
    EXPECT_NEAR(out.samples[0].sample.temp_C, 32.15, 1e-9);
    EXPECT_FALSE(out.samples[1].sample.hasTemperature());

    // HIGHRES_IMU through the workbench's own encoder, with and without a temperature.
    std::vector<WireSample> samples(2);
    samples[0].sample.acc_mps2 = Vec3(0, 0, -kStandardGravity_mps2);
    samples[0].sample.temp_C = 41.5;
    samples[1].sample.t_s = 0.01;
    samples[1].sequence = 1;
    const auto highres = makeDecoder("mavlink");
    DecodedBatch hr;
    for (const WireSample& s : samples) highres->feed(encodeSample("mavlink", s), hr);
    highres->finish(hr);
    ASSERT_EQ(hr.samples.size(), 2u);
    EXPECT_NEAR(hr.samples[0].sample.temp_C, 41.5, 1e-5);
    EXPECT_FALSE(hr.samples[1].sample.hasTemperature());
}

TEST(Mavlink, CrcCheckValue) {
    const std::string check = "123456789";
    EXPECT_EQ(mavlink::crcMcrf4xx(Bytes(check.begin(), check.end())), 0x6F91);
}

TEST(Mavlink, ReadsVersionOneSignedVersionTwoAndSkipsUnknownMessagesInStep) {
    namespace mv = mavlink;
    Bytes bytes;
    // v1 SCALED_IMU: level board at rest, 1000 mG up is -Z in FRD.
    mv::Frame scaled;
    scaled.version = 1;
    scaled.message = mv::kScaledImu;
    mv::putU32(scaled.payload, 0, 1500);
    mv::putI16(scaled.payload, 8, -1000);
    mv::putI16(scaled.payload, 10, 100);  // xgyro 0.1 rad/s
    mv::putI16(scaled.payload, 16, 250);  // xmag 25 uT
    auto f = mv::encode(scaled);
    bytes.insert(bytes.end(), f.begin(), f.end());
    // An unknown message in step (id 253, STATUSTEXT-sized), skipped by its length.
    Bytes unknown = {0xFD, 4, 0, 0, 1, 1, 1, 253, 0, 0, 0xFE, 0xFD, 0xFE, 0xFD, 0x12, 0x34};
    bytes.insert(bytes.end(), unknown.begin(), unknown.end());
    // v2 ATTITUDE, signed (incompat flag 1, 13 signature bytes).
    mv::Frame att;
    att.message = mv::kAttitude;
    mv::putU32(att.payload, 0, 1500);
    mv::putF32(att.payload, 12, static_cast<float>(std::numbers::pi / 2.0));  // yaw 90 deg
    f = mv::encode(att);
    f[2] = 0x01;
    // Re-checksum with the flag set (the flag is inside the CRC).
    f.resize(f.size() - 2);
    std::uint16_t crc = mv::crcMcrf4xx(std::span(f).subspan(1));
    const std::uint8_t extra = mv::messageInfo(mv::kAttitude)->crc_extra;
    crc = mv::crcMcrf4xx(std::span(&extra, 1), crc);
    f.push_back(static_cast<std::uint8_t>(crc));
    f.push_back(static_cast<std::uint8_t>(crc >> 8));
    for (int i = 0; i < 13; ++i) f.push_back(static_cast<std::uint8_t>(i));
    bytes.insert(bytes.end(), f.begin(), f.end());
    const auto decoder = makeDecoder("mavlink");
    DecodedBatch out;
    decoder->feed(bytes, out);
    decoder->finish(out);
    ASSERT_EQ(out.samples.size(), 1u);
    EXPECT_NEAR(out.samples[0].sample.acc_mps2.z(), -kStandardGravity_mps2, 1e-9);
    EXPECT_NEAR(out.samples[0].sample.gyro_radps.x(), 0.1, 1e-12);
    EXPECT_NEAR(out.samples[0].sample.mag_uT.x(), 25.0, 1e-12);
    EXPECT_NEAR(out.samples[0].sample.t_s, 1.5, 1e-12);
    ASSERT_EQ(out.references.size(), 1u);
    EXPECT_NEAR(eulerFromQuat(out.references[0].attitude).yaw_rad, std::numbers::pi / 2.0, 1e-6);
    EXPECT_EQ(decoder->stats().rejected(), 0u);
    EXPECT_EQ(decoder->stats().garbage_bytes, 0u);
}

// Measured: a logger's milliseconds in the first column, no header, were read as seconds (a
// 10 s run spanned 9990 s). Unstated, the unit is the one the steps make a plausible rate.
TEST(AsciiDecoder, AnUnstatedTimeUnitIsInferredFromTheSteps) {
    for (const auto& [unit, per_s] : {std::pair{"s", 1.0}, {"ms", 1e3}, {"us", 1e6}}) {
        std::string text;
        for (int i = 0; i < 1000; ++i)
            text += std::to_string(12.0 * per_s + i * 0.01 * per_s) + ",0,0,-9.8,0,0,0,20,0,40\n";
        const auto decoder = makeDecoder("ascii");
        DecodedBatch out;
        decoder->feed(Bytes(text.begin(), text.end()), out);
        decoder->finish(out);
        ASSERT_EQ(out.samples.size(), 1000u) << unit;
        EXPECT_NEAR(out.samples.back().sample.t_s - out.samples.front().sample.t_s, 9.99, 1e-6)
            << unit;
        EXPECT_EQ(decoder->describe(),
                  std::string("time column in ") + unit + " (inferred from its steps)");
    }
    // A stated unit is taken as stated.
    const std::string stated =
        "t_s,ax,ay,az,gx,gy,gz,mx,my,mz\n0,0,0,-9.8,0,0,0,20,0,40\n"
        "10,0,0,-9.8,0,0,0,20,0,40\n";
    const auto decoder = makeDecoder("ascii");
    DecodedBatch out;
    decoder->feed(Bytes(stated.begin(), stated.end()), out);
    decoder->finish(out);
    ASSERT_EQ(out.samples.size(), 2u);
    EXPECT_DOUBLE_EQ(out.samples[1].sample.t_s, 10.0);
}

// Measured: Adafruit's sketches print int(a * 8192 / 9.8); read at 9.80665 their acceleration
// was 0.068 % high. Their banner or their Uni: lines tell the variant; an option names it.
TEST(MotionCalDecoder, ReadsAdafruitsScaleWhenTheStreamShowsIt) {
    const int counts = static_cast<int>(kStandardGravity_mps2 * 8192 / 9.8);  // 1 g, Adafruit
    const std::string raw = "Raw:0,0," + std::to_string(counts) + ",0,0,0,200,0,400\n";
    const std::string uni = "Uni:0.00,0.00,9.81,0.0000,0.0000,0.0000,20.00,0.00,40.00\n";
    auto decodeZ = [&](const std::string& text, const std::string& variant, std::string* said) {
        DecoderOptions o;
        o.motioncal_variant = variant;
        const auto d = makeDecoder("motioncal", o);
        DecodedBatch out;
        d->feed(Bytes(text.begin(), text.end()), out);
        d->finish(out);
        if (said) *said = d->describe();
        return out.samples.empty() ? 0.0 : out.samples.front().sample.acc_mps2.z();
    };
    std::string said;
    const double exact = counts * 9.8 / 8192.0;
    EXPECT_NEAR(decodeZ("Adafruit AHRS - IMU Calibration!\n" + raw + raw, "", &said), exact, 1e-9);
    EXPECT_NE(said.find("Adafruit"), std::string::npos) << said;
    EXPECT_NEAR(decodeZ(raw + uni + raw + uni, "", &said), exact, 1e-9);
    EXPECT_NEAR(decodeZ(raw + raw, "adafruit", nullptr), exact, 1e-9);
    // PJRC's NXP sketch: nothing Adafruit in the stream, standard gravity.
    EXPECT_NEAR(decodeZ(raw + raw, "", &said), counts * kStandardGravity_mps2 / 8192.0, 1e-9);
    EXPECT_NE(said.find("NXP"), std::string::npos) << said;
    DecoderOptions bad;
    bad.motioncal_variant = "sparkfun";
    EXPECT_THROW(makeDecoder("motioncal", bad), std::invalid_argument);
}

// Measured: a board already streaming "millis,ax,...,mz" was joined just after the first comma;
// the 9 numbers caught fixed the layout at "9 columns, no time", and every real line after it
// was rejected (record: "no known protocol detected", or 1 sample of 301 with --protocol
// ascii). With no header, the layout is the one consecutive lines agree on.
TEST(AsciiDecoder, AStreamJoinedMidLineKeepsItsLayout) {
    std::string lines;
    for (int i = 0; i < 300; ++i)
        lines += std::to_string(1000 + 10 * i) + ",0.0012,-0.0198,9.81,0.1,-0.2,0.05,20,-5,40\r\n";
    for (const std::string& cut :
         {std::string("0.0012,-0.0198,9.81,0.1,-0.2,0.05,20,-5,40\r\n"),
          std::string(".81,0.1,-0.2,0.05,20,-5,40\r\n"), std::string("-5,40\r\n"), std::string()}) {
        const std::string text = cut + lines;
        const Bytes bytes(text.begin(), text.end());
        EXPECT_EQ(detectProtocol(bytes).value_or("none"), "ascii") << cut;
        const auto decoder = makeDecoder("ascii");
        DecodedBatch out;
        decoder->feed(bytes, out);
        decoder->finish(out);
        ASSERT_EQ(out.samples.size(), 300u) << cut;
        EXPECT_LE(decoder->stats().rejected(), 1u) << cut;
        EXPECT_NEAR(out.samples.back().sample.t_s - out.samples.front().sample.t_s, 2.99, 1e-9);
        EXPECT_NEAR(out.samples.front().sample.mag_uT.z(), 40.0, 1e-12);
    }
    // A stream of two lines has its layout too.
    const std::string two = "0,0,-9.8,0,0,0,20,0,40\n1,0,-9.8,0,0,0,20,0,40\n";
    const auto decoder = makeDecoder("ascii");
    DecodedBatch out;
    decoder->feed(Bytes(two.begin(), two.end()), out);
    decoder->finish(out);
    EXPECT_EQ(out.samples.size(), 2u);
}

// Measured: a stream of Uni: lines only was described as "PJRC/NXP's Raw: scale ..., recognised
// from the stream", with not one Raw: line in it.
TEST(MotionCalDecoder, AStreamOfUniLinesIsSaidToBeOne) {
    std::string text;
    for (int i = 0; i < 50; ++i)
        text += "Uni:0.00,0.00,9.81,0.0100,0.0000,0.0000,20.00,0.00,40.00\r";
    const auto d = makeDecoder("motioncal");
    DecodedBatch out;
    d->feed(Bytes(text.begin(), text.end()), out);
    d->finish(out);
    EXPECT_EQ(out.samples.size(), 50u);
    EXPECT_EQ(d->describe().find("Raw:"), std::string::npos) << d->describe();
    EXPECT_NE(d->describe().find("Uni:"), std::string::npos) << d->describe();
}

// ASCII has no sequence numbers: with a time column, lost samples are counted by its steps.
TEST(AsciiDecoder, CountsLostSamplesByItsTimeColumn) {
    std::string text = "t_s,ax,ay,az,gx,gy,gz,mx,my,mz\n";
    int dropped = 0;
    for (int i = 0; i < 500; ++i) {
        if (i % 50 == 25) {
            ++dropped;
            continue;
        }
        text += std::to_string(0.01 * i) + ",0,0,-9.8,0,0,0,20,0,40\n";
    }
    const auto decoder = makeDecoder("ascii");
    DecodedBatch out;
    decoder->feed(Bytes(text.begin(), text.end()), out);
    decoder->finish(out);
    EXPECT_EQ(out.samples.size(), 490u);
    EXPECT_EQ(decoder->stats().samples_lost, static_cast<std::uint64_t>(dropped));
}

// Measured: text lines have no checksum; with 1 % damaged bytes 8-475 corrupted samples per 2000
// were accepted and nothing said so. Now they are counted as flagged; a clean stream of a
// tumbling board flags none.
TEST(TextFormats, DamagedSamplesAreFlaggedAndCleanOnesAreNot) {
    for (const std::string format : {"motioncal", "ascii"}) {
        const auto stream = simulatedStream(2000, false);
        const Bytes clean = concat(encodeAll(format, stream));
        auto decoder = makeDecoder(format);
        decodeAll(*decoder, clean);
        EXPECT_EQ(decoder->stats().samples_flagged, 0u) << format;
        Bytes damaged = clean;
        std::mt19937 rng(21);
        std::uniform_real_distribution<double> u(0.0, 1.0);
        std::uniform_int_distribution<int> digit('0', '9');
        for (auto& b : damaged)
            if (b >= '0' && b <= '9' && u(rng) < 0.01) b = static_cast<std::uint8_t>(digit(rng));
        decoder = makeDecoder(format);
        const DecodedBatch out = decodeAll(*decoder, damaged);
        std::size_t wrong = 0;
        for (std::size_t i = 0, j = 0; i < out.samples.size() && j < stream.size(); ++i, ++j)
            wrong += !close(out.samples[i].sample, stream[j].sample, toleranceOf(format));
        EXPECT_GT(decoder->stats().samples_flagged, 0u) << format << ": " << wrong << " wrong";
    }
}

// A reading beyond any sensor's range (imu_sample.h: 400 g, 400 rad/s, 10 mT) is garbage that
// passed the frame's check, not a measurement. Before, it was delivered (a text format flagged
// it): 1e30 m/s^2 reached the filters and the recording, and the session file was then refused
// on reading. Now the sample is dropped and counted as a malformed frame, in every format whose
// wire can carry such a number.
TEST(AllFormats, AReadingBeyondAnySensorsRangeIsDroppedAndCounted) {
    for (const std::string& format : kFormats) {
        if (format == "motioncal") continue;  // Raw: holds 16-bit counts; Uni: below
        auto stream = simulatedStream(40, false);
        stream[10].sample.acc_mps2.x() = 5000.0;
        stream[20].sample.gyro_radps.y() = -450.0;
        stream[30].sample.mag_uT.z() = 2.0e4;
        const bool binary =
            format == "native" || format == "mavlink" || format == "xsens" || format == "ximu3";
        if (binary) {  // a float's NaN in y or z (a review: only one in x was caught)
            stream[15].sample.acc_mps2.z() = std::nan("");
            stream[25].sample.gyro_radps.y() = std::nan("");
        }
        auto decoder = makeDecoder(format);
        const DecodedBatch out = decodeAll(*decoder, concat(encodeAll(format, stream)));
        for (const DecodedSample& d : out.samples)
            EXPECT_TRUE(readingsWithinSensorRanges(d.sample)) << format;
        // x-IMU3's field is a message of its own: refusing it leaves its sample, without a field.
        const std::size_t kept = format == "ximu3" ? 36u : binary ? 35u : 37u;
        EXPECT_EQ(out.samples.size(), kept) << format;
        EXPECT_EQ(decoder->stats().frames_bad_length, binary ? 5u : 3u) << format;
    }
    const std::string uni =
        "Uni:0.1,0.2,9.8,0.01,0.02,0.03,20.0,5.0,40.0\r\n"
        "Uni:1e30,0.2,9.8,0.01,0.02,0.03,20.0,5.0,40.0\r\n"
        "Uni:0.1,0.2,9.8,0.01,0.02,0.03,20.0,5.0,40.0\r\n";
    auto decoder = makeDecoder("motioncal");
    const DecodedBatch out = decodeAll(*decoder, Bytes(uni.begin(), uni.end()));
    EXPECT_EQ(out.samples.size(), 2u);
    EXPECT_EQ(decoder->stats().frames_bad_length, 1u);
}
