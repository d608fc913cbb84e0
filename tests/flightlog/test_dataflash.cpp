// SPDX-License-Identifier: GPL-3.0-or-later
// The ArduPilot DataFlash reader on logs written here message by message with ArduPilot's own
// FMT definitions (AP_InertialSensor, AP_Compass, AP_AHRS logging of ArduPilot 4.x; the
// layouts of older logs), damaged in the ways real logs are, and a simulated flight written as
// a DataFlash log and scored against its ATT.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <numbers>

#include "dataflash_writer.h"
#include "imuwb/evaluation.h"
#include "imuwb/filter_factory.h"
#include "imuwb/flightlog/flight_log_session.h"
#include "imuwb/frames.h"
#include "imuwb/orientation_error.h"
#include "imuwb/sim/simulator.h"

using namespace imuwb;
using namespace imuwb::flightlog;

namespace {

using Bytes = std::vector<std::uint8_t>;
using imuwb::test::DataflashWriter;
using imuwb::test::defineArduPilot4;
constexpr double kDeg = std::numbers::pi / 180.0;

void imu(DataflashWriter& w, double t_s, int instance, const Vec3& gyro, const Vec3& acc,
         double temp_C) {
    w.add("IMU", {t_s * 1e6, double(instance), gyro.x(), gyro.y(), gyro.z(), acc.x(), acc.y(),
                  acc.z(), 0.0, 0.0, temp_C, 1.0, 1.0, 400.0, 400.0});
}

void mag(DataflashWriter& w, double t_s, int instance, const Vec3& field_mG) {
    w.add("MAG", {t_s * 1e6, double(instance), field_mG.x(), field_mG.y(), field_mG.z(), 10.0, -5.0,
                  3.0, 0.0, 0.0, 0.0, 1.0, t_s * 1e6});
}

// ATT's yaw is 0..360 (a uint16 of centidegrees).
void att(DataflashWriter& w, double t_s, const EulerZyx& e) {
    double yaw_deg = std::fmod(e.yaw_rad / kDeg, 360.0);
    if (yaw_deg < 0.0) yaw_deg += 360.0;
    w.add("ATT", {t_s * 1e6, 0.0, e.roll_rad / kDeg, 0.0, e.pitch_rad / kDeg, 0.0, yaw_deg, 0.0,
                  0.0, 3.0});
}

// A copter sitting rolled by 10 deg and turning at 30 deg/s about down: IMU at 400 Hz (two
// instances, the second reading other values), MAG at 10 Hz (two instances), ATT at 10 Hz.
Bytes turningCopter(double duration_s = 2.0) {
    DataflashWriter w;
    defineArduPilot4(w);
    w.add("MSG", {0.0, std::string("ArduCopter V4.5.7 (2a3dc4b7)")});
    w.add("MSG", {0.0, std::string("CubeOrange 00370032 31305110 31383938")});
    w.add("PARM", {0.0, std::string("COMPASS_DEC"), 0.2, 0.0});
    w.add("PARM", {0.0, std::string("INS_ACCOFFS_X"), 0.05, 0.0});
    const double t0 = 12.5;  // the log starts after boot
    for (int k = 0; k < static_cast<int>(duration_s * 400); ++k) {
        const double t = t0 + k / 400.0;
        imu(w, t, 0, Vec3(0.001, -0.002, 30.0 * kDeg), Vec3(0.1, -1.7, -9.65), 41.5);
        imu(w, t, 1, Vec3(5.0, 5.0, 5.0), Vec3(1.0, 1.0, 1.0), 20.0);
        if (k % 40 == 0) {
            mag(w, t + 0.001, 0, Vec3(180.0, -42.0, 410.0));
            mag(w, t + 0.001, 1, Vec3(999.0, 999.0, 999.0));
            att(w, t, {10.0 * kDeg, -2.0 * kDeg, (100.0 + 30.0 * (t - t0)) * kDeg});
        }
    }
    return w.bytes();
}

}  // namespace

TEST(Dataflash, AnArduCopterLogBecomesASession) {
    const DataflashLog log = parseDataflash(turningCopter());
    EXPECT_TRUE(log.problems.empty());
    EXPECT_EQ(log.garbage_bytes, 0u);
    EXPECT_EQ(log.messages.at("IMU").size(), 1600u);
    EXPECT_DOUBLE_EQ(log.parameters.at("INS_ACCOFFS_X"), 0.05f);
    FlightLogReport report;
    const Session s = dataflashSession(log, &report);
    ASSERT_EQ(s.samples.size(), 800u);
    EXPECT_EQ(*s.findMetadata("source"), "ArduPilot DataFlash log");
    EXPECT_EQ(*s.findMetadata("board"), "ArduCopter V4.5.7 (2a3dc4b7)");
    EXPECT_DOUBLE_EQ(s.samples.front().t_s, 0.0);
    EXPECT_NEAR(s.samples.back().t_s, 799 / 400.0, 1e-9);
    const ImuSample& first = s.samples.front();
    EXPECT_NEAR(first.gyro_radps.z(), 30.0 * kDeg, 1e-6);  // instance 0's, not 1's
    EXPECT_NEAR(first.acc_mps2.y(), -1.7, 1e-6);
    EXPECT_NEAR(first.temp_C, 41.5, 1e-6);
    // Milligauss to microtesla, each reading once: on the sample after it (t + 1 ms).
    EXPECT_TRUE(first.mag_uT.isZero());
    EXPECT_NEAR(s.samples[1].mag_uT.x(), 18.0, 1e-9);
    EXPECT_NEAR(s.samples[1].mag_uT.z(), 41.0, 1e-9);
    EXPECT_TRUE(s.samples[2].mag_uT.isZero());
    int readings = 0;
    for (const ImuSample& x : s.samples) readings += !x.mag_uT.isZero();
    EXPECT_EQ(readings, 20);
    // ATT slerped onto every sample, turned by -COMPASS_DEC (0.2 rad) into the magnetic frame.
    ASSERT_EQ(s.reference.size(), s.samples.size());
    const std::size_t k = 220;  // between two ATT messages
    const double t = s.samples[k].t_s;
    const Quat expected = Quat(Eigen::AngleAxisd(-0.2, Vec3::UnitZ())) *
                          quatFromEuler({10.0 * kDeg, -2.0 * kDeg, (100.0 + 30.0 * t) * kDeg});
    EXPECT_LT(orientationError(s.reference[k], expected).total_rad, 0.02 * kDeg);
    EXPECT_NE(s.findMetadata("import")->find("COMPASS_DEC"), std::string::npos);
    EXPECT_NE(s.findMetadata("import")->find("instance 0 of 2"), std::string::npos);
}

TEST(Dataflash, OlderLayoutsAreReadByTheirFmt) {
    // Before ArduPilot 4.0: no instance column (IMU, IMU2 are the instances); before 3.3 the
    // time in milliseconds.
    DataflashWriter w;
    w.fmt(70, "IMU", "IffffffIIf", "TimeMS,GyrX,GyrY,GyrZ,AccX,AccY,AccZ,ErrG,ErrA,Temp");
    w.fmt(71, "IMU2", "IffffffIIf", "TimeMS,GyrX,GyrY,GyrZ,AccX,AccY,AccZ,ErrG,ErrA,Temp");
    w.fmt(72, "MAG", "Ihhhhhhhhh", "TimeMS,MagX,MagY,MagZ,OfsX,OfsY,OfsZ,MOfsX,MOfsY,MOfsZ");
    for (int k = 0; k < 100; ++k) {
        const double ms = 5000.0 + 20.0 * k;
        w.add("IMU", {ms, 0.01, 0.02, 0.03, 0.0, 0.0, -9.8, 0.0, 0.0, 30.0});
        w.add("IMU2", {ms, 9.0, 9.0, 9.0, 0.0, 0.0, -9.8, 0.0, 0.0, 30.0});
        if (k % 5 == 0) w.add("MAG", {ms, 200.0, 0.0, 400.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0});
    }
    const Session s = dataflashSession(parseDataflash(w.bytes()));
    ASSERT_EQ(s.samples.size(), 100u);
    EXPECT_NEAR(s.samples.back().t_s, 99 * 0.020, 1e-9);
    EXPECT_NEAR(s.samples[3].gyro_radps.z(), 0.03, 1e-7);
    EXPECT_NEAR(s.samples[5].mag_uT.z(), 40.0, 1e-9);
    EXPECT_TRUE(s.samples[3].hasTemperature());  // "Temp" before 4.0, "T" since
    EXPECT_TRUE(s.reference.empty());
}

TEST(Dataflash, DamageIsSkippedAndSaidWhere) {
    Bytes b = turningCopter();
    const std::size_t at = b.size() / 2;
    const Bytes garbage(37, 0x55);
    b.insert(b.begin() + static_cast<std::ptrdiff_t>(at), garbage.begin(), garbage.end());
    // A block's unwritten tail, and a message cut off by the end.
    b.insert(b.end(), 200, 0xFF);
    b.insert(b.end(), {0xA3, 0x95, 66, 1, 2, 3});
    const DataflashLog log = parseDataflash(b);
    ASSERT_EQ(log.problems.size(), 2u);
    // Where the message the garbage split ends, within the garbage and the message after it.
    const std::size_t imu_length = 3 + 51;
    EXPECT_GE(log.problems.front().offset, at);
    EXPECT_LE(log.problems.front().offset, at + garbage.size() + imu_length);
    EXPECT_NE(log.problems.front().what.find("bytes that are no message"), std::string::npos);
    // The split message itself, read with garbage in it, is dropped: no sample reads 0x55s.
    EXPECT_NE(log.problems.front().what.find("message before them dropped"), std::string::npos)
        << log.problems.front().what;
    EXPECT_GT(log.garbage_bytes, 0u);
    EXPECT_LE(log.garbage_bytes, garbage.size() + imu_length);
    EXPECT_EQ(log.trailing_bytes, 206u);
    // A log that ends inside a message was cut short (a brownout): damage, said with its place.
    EXPECT_EQ(log.problems.back().offset, b.size() - 206);
    EXPECT_NE(log.problems.back().what.find("ends inside a message"), std::string::npos);
    FlightLogReport report;
    const Session s = dataflashSession(log, &report);
    // At most the one message the garbage split is lost, and every sample is the copter's.
    EXPECT_GE(s.samples.size(), 799u);
    for (const ImuSample& x : s.samples) {
        EXPECT_NEAR(x.gyro_radps.z(), 30.0 * kDeg, 1e-6) << x.t_s;
        EXPECT_NEAR(x.acc_mps2.z(), -9.65, 1e-6) << x.t_s;
    }
    ASSERT_NE(s.findMetadata("damage"), nullptr);
    EXPECT_EQ(report.problems.size(), 2u);
    // A block log's blank tail (0xFF) after the last whole message is no damage.
    Bytes blank = turningCopter(0.1);
    blank.insert(blank.end(), 300, 0xFF);
    const DataflashLog tail = parseDataflash(blank);
    EXPECT_TRUE(tail.problems.empty());
    EXPECT_EQ(tail.trailing_bytes, 300u);
    EXPECT_EQ(tail.garbage_bytes, 0u);
}

// Exactly the bytes AP_Logger writes for one ATT message (Roll 10 deg, Pitch -2.5 deg, Yaw
// 350.25 deg as centidegrees; TimeUS 1 s), after ArduPilot 4's FMT for ATT, written by hand.
TEST(Dataflash, AttAsAutopilotsWriteIt) {
    Bytes b = {0xA3, 0x95, 0x80, 68, 3 + 8 + 8 + 8 + 1, 'A', 'T', 'T', 0};
    const std::string format = "QccccCCCCB";
    const std::string columns = "TimeUS,DesRoll,Roll,DesPitch,Pitch,DesYaw,Yaw,ErrRP,ErrYaw,AEKF";
    for (std::size_t i = 0; i < 16; ++i) b.push_back(i < format.size() ? format[i] : 0);
    for (std::size_t i = 0; i < 64; ++i) b.push_back(i < columns.size() ? columns[i] : 0);
    const Bytes att = {0xA3, 0x95, 68,   0x40, 0x42, 0x0F,
                       0x00, 0x00, 0x00, 0x00, 0x00,   // TimeUS 1 000 000
                       0x00, 0x00, 0xE8, 0x03,         // DesRoll 0, Roll 1000
                       0x00, 0x00, 0x06, 0xFF,         // DesPitch 0, Pitch -250
                       0x00, 0x00, 0xD1, 0x88,         // DesYaw 0, Yaw 35025
                       0x00, 0x00, 0x00, 0x00, 0x03};  // ErrRP, ErrYaw, AEKF
    b.insert(b.end(), att.begin(), att.end());
    const DataflashLog log = parseDataflash(b);
    ASSERT_EQ(log.messages.at("ATT").size(), 1u);
    const DataflashLog::Message& m = log.messages.at("ATT").front();
    const DataflashFormat& f = log.format(m);
    EXPECT_DOUBLE_EQ(log.value(m, *DataflashLog::field(f, "TimeUS")), 1e6);
    EXPECT_DOUBLE_EQ(log.value(m, *DataflashLog::field(f, "Roll")), 10.0);
    EXPECT_DOUBLE_EQ(log.value(m, *DataflashLog::field(f, "Pitch")), -2.5);
    EXPECT_DOUBLE_EQ(log.value(m, *DataflashLog::field(f, "Yaw")), 350.25);
    EXPECT_DOUBLE_EQ(log.value(m, *DataflashLog::field(f, "AEKF")), 3.0);
}

// Messages of a type whose FMT was lost (it is written once, at the start) are skipped, said
// once for the type, and do not cost the messages between them.
TEST(Dataflash, ATypeNoFmtDefinesIsSkippedAndSaidOnce) {
    DataflashWriter w;
    defineArduPilot4(w);
    w.fmt(90, "XKF1", "QBffffff", "TimeUS,C,Roll,Pitch,Yaw,VN,VE,VD");
    for (int k = 0; k < 50; ++k) {
        imu(w, 1.0 + k / 100.0, 0, Vec3(0.0, 0.0, 0.1), Vec3(0.0, 0.0, -9.8), 30.0);
        w.add("XKF1", {1e6 + k * 1e4, 0.0, 1.0, 2.0, 3.0, 0.0, 0.0, 0.0});
    }
    Bytes b = w.bytes();
    // Take XKF1's FMT out: its 50 messages have a header and no definition.
    const std::size_t fmt_at = 5 * 89;
    ASSERT_EQ(b[fmt_at + 3], 90);
    b.erase(b.begin() + static_cast<std::ptrdiff_t>(fmt_at),
            b.begin() + static_cast<std::ptrdiff_t>(fmt_at + 89));
    const DataflashLog log = parseDataflash(b);
    ASSERT_EQ(log.problems.size(), 1u);
    EXPECT_NE(log.problems.front().what.find("50 messages of type 90, which no FMT defines"),
              std::string::npos)
        << log.problems.front().what;
    EXPECT_EQ(log.messages.at("IMU").size(), 50u);  // none dropped for the XKF1 after it
    EXPECT_EQ(dataflashSession(log).samples.size(), 50u);

    // Two lost types back to back, each counted and named, and a cut message after them at
    // the end: still said as a cut.
    Bytes two = b;
    for (int k = 0; k < 5; ++k) {
        two.insert(two.end(), {0xA3, 0x95, 91, 1, 2, 3, 4, 5, 6, 7, 8, 9});
        two.insert(two.end(), {0xA3, 0x95, 92, 9, 8, 7, 6, 5, 4, 3, 2, 1});
    }
    two.insert(two.end(), {0xA3, 0x95, 66, 0, 0, 0});  // an IMU message cut after 3 bytes
    const DataflashLog lost = parseDataflash(two);
    std::string problems;
    for (const auto& p : lost.problems) problems += p.what + "\n";
    EXPECT_NE(problems.find("5 messages of type 91"), std::string::npos) << problems;
    EXPECT_NE(problems.find("5 messages of type 92"), std::string::npos) << problems;
    EXPECT_NE(problems.find("ends inside a message"), std::string::npos) << problems;
    EXPECT_EQ(lost.problems.size(), 4u) << problems;
}

// A bit flipped in the high bytes of one TimeUS (no checksum can catch it) put that message
// far ahead: every later message was then "not after the last" and dropped, silently.
TEST(Dataflash, OneWildTimestampCostsOneSample) {
    Bytes b = turningCopter(1.0);
    const DataflashLog clean = parseDataflash(b);
    const DataflashLog::Message& m = clean.messages.at("IMU")[100];  // instance 0, sample 50
    b[m.body + 5] ^= 0x40;                                           // TimeUS += 2^46 us
    FlightLogReport report;
    const Session s = dataflashSession(parseDataflash(b), &report);
    EXPECT_EQ(s.samples.size(), 399u);
    std::string notes;
    for (const std::string& n : report.notes) notes += n + "\n";
    EXPECT_NE(notes.find("1 IMU message out of time order dropped"), std::string::npos) << notes;
    // The first and the last sample's time wild: add() keeps them (nothing after or before
    // says so); the ends are dropped as well, and the span is the flight's.
    Bytes ends = turningCopter(1.0);
    const DataflashLog whole = parseDataflash(ends);
    ends[whole.messages.at("IMU").front().body + 5] ^= 0x40;
    ends[whole.messages.at("IMU")[798].body + 5] ^= 0x40;  // instance 0's last
    const Session trimmed = dataflashSession(parseDataflash(ends));
    EXPECT_EQ(trimmed.samples.size(), 398u);
    EXPECT_NEAR(trimmed.samples.back().t_s, 397 / 400.0, 1e-9);
}

// A type defined again with another layout (a log appended to after a firmware update): the
// messages of each layout are read by their own FMT, not all refused for the other's.
TEST(Dataflash, ATypeDefinedAgainIsReadByEachDefinition) {
    DataflashWriter w;
    defineArduPilot4(w);
    for (int k = 0; k < 20; ++k)
        imu(w, 1.0 + k / 100.0, 0, Vec3(0.0, 0.0, 0.1), Vec3(0.0, 0.0, -9.8), 30.0);
    w.fmt(66, "IMU", "QBffffff", "TimeUS,I,GyrX,GyrY,GyrZ,AccX,AccY,AccZ");
    for (int k = 20; k < 40; ++k) w.add("IMU", {1e6 + k * 1e4, 0.0, 0.0, 0.0, 0.2, 0.0, 0.0, -9.8});
    const Session s = dataflashSession(parseDataflash(w.bytes()));
    ASSERT_EQ(s.samples.size(), 40u);
    EXPECT_NEAR(s.samples[5].gyro_radps.z(), 0.1, 1e-6);
    EXPECT_NEAR(s.samples[30].gyro_radps.z(), 0.2, 1e-6);
    EXPECT_TRUE(s.samples[5].hasTemperature());
}

// A log whose IMU 0 is not there (disabled, failed) says which instances it has.
TEST(Dataflash, NoImuInstanceZeroSaysWhichThereAre) {
    DataflashWriter w;
    defineArduPilot4(w);
    for (int k = 0; k < 20; ++k) {
        imu(w, 1.0 + k / 100.0, 1, Vec3::Zero(), Vec3(0.0, 0.0, -9.8), 30.0);
        imu(w, 1.0 + k / 100.0, 2, Vec3::Zero(), Vec3(0.0, 0.0, -9.8), 30.0);
    }
    try {
        (void)dataflashSession(parseDataflash(w.bytes()));
        FAIL() << "a session without IMU instance 0";
    } catch (const DataflashError& e) {
        EXPECT_NE(std::string(e.what()).find("instances 1 (20 messages), 2 (20 messages)"),
                  std::string::npos)
            << e.what();
    }
}

TEST(Dataflash, AFmtThatDoesNotAddUpIsAProblemNotAGuess) {
    DataflashWriter w;
    defineArduPilot4(w);
    // A FMT whose length (20) disagrees with its fields' (3 + 8 + 1 + 4 = 16), and one with a
    // character that is not DataFlash's; a message of each follows.
    // (A FMT message: header 0..2, type 3, length 4, name 5..8, format 9..24, columns.)
    w.fmt(90, "XYZ", "QBf", "TimeUS,I,V");
    w.bytes()[w.bytes().size() - 89 + 4] = 20;
    w.fmt(91, "ODD", "QQ", "TimeUS,W");  // length 19
    w.bytes()[w.bytes().size() - 89 + 10] = 'w';
    Bytes xyz = {0xA3, 0x95, 90};
    xyz.resize(20, 0x11);
    Bytes odd = {0xA3, 0x95, 91};
    odd.resize(19, 0x22);
    w.bytes().insert(w.bytes().end(), xyz.begin(), xyz.end());
    w.bytes().insert(w.bytes().end(), odd.begin(), odd.end());
    for (int k = 0; k < 10; ++k) imu(w, k / 100.0, 0, Vec3::Zero(), Vec3(0, 0, -9.8), 25.0);
    const DataflashLog log = parseDataflash(w.bytes());
    // Two problems, the FMTs'; their messages are skipped by the length the FMT gave, not
    // taken for damage (which would drop the message before each).
    ASSERT_EQ(log.problems.size(), 2u);
    EXPECT_NE(log.problems[0].what.find("FMT of type 90 (XYZ): length 20 for fields of 16 bytes"),
              std::string::npos)
        << log.problems[0].what;
    EXPECT_NE(log.problems[1].what.find("'w'"), std::string::npos) << log.problems[1].what;
    EXPECT_EQ(log.messages.count("XYZ"), 0u);
    EXPECT_EQ(log.garbage_bytes, 0u);
    EXPECT_EQ(dataflashSession(log).samples.size(), 10u);
}

TEST(Dataflash, WhatIsNotADataflashLogIsRefusedWithTheReason) {
    Bytes noise(5000);
    for (std::size_t i = 0; i < noise.size(); ++i) noise[i] = static_cast<std::uint8_t>(i * 7 + 3);
    try {
        (void)parseDataflash(noise);
        FAIL() << "noise parsed";
    } catch (const DataflashError& e) {
        EXPECT_NE(std::string(e.what()).find("not an ArduPilot DataFlash log"), std::string::npos);
    }
    DataflashWriter w;
    defineArduPilot4(w);
    w.add("MSG", {0.0, std::string("ArduPlane V4.5.0")});
    try {
        (void)dataflashSession(parseDataflash(w.bytes()));
        FAIL() << "a log without IMU messages gave a session";
    } catch (const DataflashError& e) {
        EXPECT_NE(std::string(e.what()).find("no IMU message"), std::string::npos);
    }
    // Every truncation of a log parses, keeps what came before the cut and throws nothing
    // but DataflashError (only when nothing whole is left).
    const Bytes b = turningCopter(0.2);
    for (std::size_t n = 0; n < b.size(); n += 211) {
        try {
            const DataflashLog log = parseDataflash(Bytes(b.begin(), b.begin() + n));
            // Cut inside a message: that, and nothing else, is said.
            ASSERT_LE(log.problems.size(), 1u) << n;
            if (!log.problems.empty()) {
                EXPECT_NE(log.problems.front().what.find("ends inside a message"),
                          std::string::npos);
            }
        } catch (const DataflashError&) {
            EXPECT_LT(n, 89u);
        }
    }
}

// A simulated flight written as ArduPilot would log it (IMU 200 Hz, MAG 50 Hz in milligauss,
// ATT at 50 Hz in centidegrees from the truth) is scored against its ATT like a real log. The
// writer and the reader agree on the bytes by the tests above; this shows that the session's
// units, axes and Euler convention are the filters' (a field 10x too strong is refused by the
// disturbance gate and a swapped roll and pitch turn the reference away from the truth).
TEST(Dataflash, ASimulatedFlightScoresAgainstItsAtt) {
    sim::SimulationSpec spec;
    spec.scenario = "tumble";
    spec.rate_hz = 200.0;
    spec.duration_s = 60.0;
    spec.seed = 3;
    const Session truth = sim::simulate(spec).session;
    DataflashWriter w;
    defineArduPilot4(w);
    for (std::size_t k = 0; k < truth.samples.size(); ++k) {
        const ImuSample& x = truth.samples[k];
        const double t = 30.0 + x.t_s;
        imu(w, t, 0, x.gyro_radps, x.acc_mps2, 35.0);
        if (k % 4 == 0) {
            mag(w, t, 0, x.mag_uT / 0.1);
            att(w, t, eulerFromQuat(truth.truth[k]));
        }
    }
    const Session s = dataflashSession(parseDataflash(w.bytes()));
    ASSERT_EQ(s.samples.size(), truth.samples.size());
    EvaluationOptions options;
    options.reference = ReferenceChoice::Reference;
    const auto filter = makeFilter("robust");
    const EvaluationResult r = evaluate(*filter, s, options);
    std::printf("robust against ATT: total %.3f, inclination %.3f deg RMSE\n", r.total_rmse_deg,
                r.inclination_rmse_deg);
    EXPECT_LT(r.inclination_rmse_deg, 1.5) << r.total_rmse_deg;
    EXPECT_LT(r.total_rmse_deg, 3.0) << r.inclination_rmse_deg;
}

// ArduPilot refers ATT's yaw to true north. With COMPASS_AUTODEC on (its default) the
// declination comes from its magnetic model at the first GPS fix and is not saved: the logged
// COMPASS_DEC can be a stale 0, and the EKF's earth field (XKF2's MN, ME of core 0) says which
// declination the flight used.
TEST(Dataflash, TheReferenceLosesTheDeclinationTheFlightUses) {
    const auto log = [](double autodec, bool with_ekf) {
        DataflashWriter w;
        defineArduPilot4(w);
        w.fmt(69, "XKF2", "QBccccchhhhhhfff",
              "TimeUS,C,AX,AY,AZ,VWN,VWE,MN,ME,MD,MX,MY,MZ,IDX,IDY,IS");
        w.add("PARM", {0.0, std::string("COMPASS_AUTODEC"), autodec, 1.0});
        w.add("PARM", {0.0, std::string("COMPASS_DEC"), 0.05, 0.0});
        const double decl = 12.0 * kDeg;
        for (int k = 0; k < 100; ++k) {
            const double t = 1.0 + k / 100.0;
            imu(w, t, 0, Vec3::Zero(), Vec3(0.0, 0.0, -9.8), 30.0);
            if (k % 10 == 0) {
                att(w, t, {0.0, 0.0, 40.0 * kDeg});
                for (int core = 0; core < 2 && with_ekf; ++core) {
                    const double d = core == 0 ? decl : -30.0 * kDeg;
                    w.add("XKF2",
                          {t * 1e6, double(core), 0.0, 0.0, 0.0, 0.0, 0.0, 200.0 * std::cos(d),
                           200.0 * std::sin(d), 400.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0});
                }
            }
        }
        FlightLogReport report;
        Session s = dataflashSession(parseDataflash(w.bytes()), &report);
        std::string notes;
        for (const std::string& n : report.notes) notes += n + "\n";
        return std::pair{std::move(s), notes};
    };
    const auto yaw_deg = [](const Session& s) {
        return eulerFromQuat(s.reference[50]).yaw_rad / kDeg;
    };
    const auto [automatic, automatic_notes] = log(1.0, true);
    EXPECT_NEAR(yaw_deg(automatic), 40.0 - 12.0, 0.2) << automatic_notes;  // MN, ME in whole mG
    EXPECT_NE(automatic_notes.find("XKF2"), std::string::npos) << automatic_notes;
    const auto [fixed, fixed_notes] = log(0.0, true);  // the user's own declination
    EXPECT_NEAR(yaw_deg(fixed), 40.0 - 0.05 / kDeg, 0.05) << fixed_notes;
    const auto [unknown, unknown_notes] = log(1.0, false);
    EXPECT_NEAR(yaw_deg(unknown), 40.0 - 0.05 / kDeg, 0.05);
    EXPECT_NE(unknown_notes.find("COMPASS_DEC may not be the declination the flight used"),
              std::string::npos)
        << unknown_notes;
}

// A fit to a log's readings is a residual on top of the calibration that corrected them
// (flight_log_session.h): what did goes with the session, per sensor, "none" said too, and a
// session that never came from a log has none. A converted session file of an older workbench
// (a log's source, no key) is taken as corrected.
TEST(Dataflash, TheSessionSaysWhatCorrectedItsReadings) {
    DataflashWriter w;
    defineArduPilot4(w);
    w.add("PARM", {0.0, std::string("COMPASS_OFS_X"), 50.0, 0.0});
    w.add("PARM", {0.0, std::string("COMPASS_DIA_Y"), 0.0, 0.0});  // unset: read as 1
    w.add("PARM", {0.0, std::string("INS_ACCSCAL_X"), 1.0, 1.0});
    w.add("PARM", {0.0, std::string("INS_GYROFFS_Y"), 0.002, 0.0});
    w.add("PARM", {0.0, std::string("INS_TCAL1_ENABLE"), 1.0, 0.0});
    for (int k = 0; k < 50; ++k) imu(w, 1.0 + k / 100.0, 0, Vec3::Zero(), Vec3(0, 0, -9.8), 30.0);
    const Session s = dataflashSession(parseDataflash(w.bytes()));
    EXPECT_EQ(loggedCorrections(s, "magnetometer"), std::vector<std::string>{"COMPASS_OFS_X=50"});
    EXPECT_EQ(loggedCorrections(s, "accelerometer"),
              std::vector<std::string>{"INS_TCAL1_ENABLE=1"});
    EXPECT_EQ(loggedCorrections(s, "gyroscope"),
              (std::vector<std::string>{"INS_GYROFFS_Y=0.002", "INS_TCAL1_ENABLE=1"}));
    const std::string* mag = s.findMetadata(loggedCorrectionsKey("magnetometer"));
    ASSERT_NE(mag, nullptr);
    EXPECT_EQ(*mag, "COMPASS_OFS_X=50");

    DataflashWriter identity;
    defineArduPilot4(identity);
    identity.add("PARM", {0.0, std::string("COMPASS_OFS_X"), 0.0, 0.0});
    for (int k = 0; k < 50; ++k)
        imu(identity, 1.0 + k / 100.0, 0, Vec3::Zero(), Vec3(0, 0, -9.8), 30.0);
    const Session clean = dataflashSession(parseDataflash(identity.bytes()));
    const std::string* none = clean.findMetadata(loggedCorrectionsKey("magnetometer"));
    ASSERT_NE(none, nullptr);
    EXPECT_EQ(*none, "none");
    EXPECT_TRUE(loggedCorrections(clean, "magnetometer").empty());

    // A log without its parameters (cut before the PARM messages, a segment taken out of
    // one) does not say its readings were not corrected.
    DataflashWriter bare;
    defineArduPilot4(bare);
    for (int k = 0; k < 50; ++k)
        imu(bare, 1.0 + k / 100.0, 0, Vec3::Zero(), Vec3(0, 0, -9.8), 30.0);
    const Session unknown = dataflashSession(parseDataflash(bare.bytes()));
    for (const char* sensor : {"magnetometer", "accelerometer", "gyroscope"}) {
        const std::vector<std::string> by = loggedCorrections(unknown, sensor);
        ASSERT_EQ(by.size(), 1u) << sensor;
        EXPECT_NE(by[0].find("the log holds no"), std::string::npos) << by[0];
    }

    Session own;
    own.setMetadata("source", "serial /dev/ttyACM0");
    EXPECT_TRUE(loggedCorrections(own, "magnetometer").empty());
    Session legacy;
    legacy.setMetadata("source", "PX4 ULog");
    const std::vector<std::string> assumed = loggedCorrections(legacy, "gyroscope");
    ASSERT_EQ(assumed.size(), 1u);
    EXPECT_NE(assumed.front().find("PX4 ULog it was converted from"), std::string::npos)
        << assumed.front();
}

// ArduPilot 3.6 on states each column's unit and multiplier (FMTU, with UNIT's labels and
// MULT's numbers). The reader took MAG as milligauss and IMU as rad/s and m/s/s whatever the
// log said: a log whose MAG is in centigauss (another logger's, or a layout to come) was read
// ten times too weak, and one whose gyro is in deg/s 57 times too fast.
namespace {

struct StatedUnits {
    std::string mag_units = "s#GGGGGGGGG-s", mag_mults = "F-CCCCCCCCC-F";
    std::string imu_units = "s#EEEooo--O--zz", imu_mults = "F-000000-0---00";
};

Bytes copterWithUnits(const StatedUnits& u, bool labels = true) {
    DataflashWriter w;
    defineArduPilot4(w);
    w.fmt(69, "UNIT", "QbZ", "TimeUS,Id,Label");
    w.fmt(70, "MULT", "Qbd", "TimeUS,Id,Mult");
    w.fmt(71, "FMTU", "QBNN", "TimeUS,FmtType,UnitIds,MultIds");
    if (labels) {
        for (const auto& [id, label] : std::vector<std::pair<char, const char*>>{{'-', ""},
                                                                                 {'s', "s"},
                                                                                 {'#', "instance"},
                                                                                 {'E', "rad/s"},
                                                                                 {'k', "deg/s"},
                                                                                 {'o', "m/s/s"},
                                                                                 {'O', "degC"},
                                                                                 {'G', "Gauss"},
                                                                                 {'u', "mGauss"},
                                                                                 {'T', "T"},
                                                                                 {'z', "Hz"}})
            w.add("UNIT", {0.0, double(id), std::string(label)});
        for (const auto& [id, mult] : std::vector<std::pair<char, double>>{
                 {'-', 0.0}, {'0', 1.0}, {'B', 1e-2}, {'C', 1e-3}, {'F', 1e-6}})
            w.add("MULT", {0.0, double(id), mult});
    }
    w.add("FMTU", {0.0, 66.0, u.imu_units, u.imu_mults});
    w.add("FMTU", {0.0, 67.0, u.mag_units, u.mag_mults});
    for (int k = 0; k < 800; ++k) {
        const double t = 1.0 + k / 400.0;
        imu(w, t, 0, Vec3(0.0, 0.0, 30.0), Vec3(0.0, 0.0, -9.8), 30.0);
        if (k % 40 == 0) mag(w, t + 0.001, 0, Vec3(18.0, -4.0, 41.0));
    }
    return w.bytes();
}

Vec3 firstReading(const Session& s) {
    for (const ImuSample& x : s.samples)
        if (!x.mag_uT.isZero()) return x.mag_uT;
    return Vec3::Zero();
}

}  // namespace

TEST(Dataflash, TheUnitsTheLogStatesAreTheOnesRead) {
    {
        SCOPED_TRACE("ArduPilot's own: milligauss, rad/s");
        const Session s = dataflashSession(parseDataflash(copterWithUnits({})));
        EXPECT_NEAR(firstReading(s).x(), 1.8, 1e-9);
        EXPECT_NEAR(s.samples.front().gyro_radps.z(), 30.0, 1e-6);
    }
    {
        SCOPED_TRACE("centigauss, deg/s");
        StatedUnits u;
        u.mag_mults = "F-BBBBBBBBB-F";
        u.imu_units = "s#kkkooo--O--zz";
        FlightLogReport report;
        const Session s = dataflashSession(parseDataflash(copterWithUnits(u)), &report);
        EXPECT_NEAR(firstReading(s).x(), 18.0, 1e-9);
        EXPECT_NEAR(firstReading(s).z(), 41.0, 1e-9);
        EXPECT_NEAR(s.samples.front().gyro_radps.z(), 30.0 * kDeg, 1e-6);
        const std::string notes = *s.findMetadata("import");
        EXPECT_NE(notes.find("MAG.MagX in Gauss x 0.01"), std::string::npos) << notes;
        EXPECT_NE(notes.find("IMU.GyrX in deg/s"), std::string::npos) << notes;
    }
    {
        SCOPED_TRACE("no UNIT or MULT: ArduPilot's ids, taken as theirs");
        StatedUnits u;
        u.mag_mults = "F-BBBBBBBBB-F";
        const Session s = dataflashSession(parseDataflash(copterWithUnits(u, false)));
        EXPECT_NEAR(firstReading(s).x(), 18.0, 1e-9);
    }
    {
        SCOPED_TRACE("a magnetometer in a unit it cannot be read in: none, and said");
        StatedUnits u;
        u.mag_units = "s#TTTTTTTTT-s";
        const Session s = dataflashSession(parseDataflash(copterWithUnits(u)));
        EXPECT_TRUE(firstReading(s).isZero());
        const std::string notes = *s.findMetadata("import");
        EXPECT_NE(notes.find("MAG.MagX is in T"), std::string::npos) << notes;
    }
    {
        SCOPED_TRACE("an FMTU holds for the definition it follows, not the type defined again");
        DataflashWriter w;
        defineArduPilot4(w);
        w.fmt(71, "FMTU", "QBNN", "TimeUS,FmtType,UnitIds,MultIds");
        w.add("FMTU", {0.0, 67.0, std::string("s#GGGGGGGGG-s"), std::string("F-BBBBBBBBB-F")});
        w.add("FMTU", {0.0, 68.0, std::string("sddddhhdh-"), std::string("FBBBBBBBB-")});
        for (int k = 0; k < 400; ++k) {
            const double t = 1.0 + k / 400.0;
            imu(w, t, 0, Vec3::Zero(), Vec3(0.0, 0.0, -9.8), 30.0);
            if (k == 40) mag(w, t + 0.001, 0, Vec3(18.0, -4.0, 41.0));  // centigauss
            if (k == 100) w.fmt(67, "MAG", "QBfff", "TimeUS,I,MagX,MagY,MagZ");
            if (k == 200) w.add("MAG", {(t + 0.001) * 1e6, 0.0, 180.0, -40.0, 410.0});  // mG
        }
        const DataflashLog log = parseDataflash(w.bytes());
        const Session s = dataflashSession(log);
        std::vector<Vec3> readings;
        for (const ImuSample& x : s.samples)
            if (!x.mag_uT.isZero()) readings.push_back(x.mag_uT);
        ASSERT_EQ(readings.size(), 2u);
        EXPECT_NEAR(readings[0].x(), 18.0, 1e-9);
        EXPECT_NEAR(readings[1].x(), 18.0, 1e-4);
        // ATT's c columns already take their 1/100: FMTU's B is not applied again.
        for (const DataflashFormat& f : log.formats)
            if (f.name == "ATT") {
                EXPECT_FALSE(log.columnUnit(f, "Roll").multiplier.has_value());
                EXPECT_EQ(log.columnUnit(f, "Roll").unit, "deg");
            }
    }
    {
        SCOPED_TRACE("another unit stated without a multiplier is as stored");
        StatedUnits u;
        u.mag_units = "s#uuuuuuuuu-s";  // UNIT labels u mGauss
        u.mag_mults = "F------------";
        const Session s = dataflashSession(parseDataflash(copterWithUnits(u)));
        EXPECT_NEAR(firstReading(s).x(), 1.8, 1e-9);
    }
    {
        SCOPED_TRACE("an accelerometer in a unit it cannot be read in: refused");
        StatedUnits u;
        u.imu_units = "s#EEEkkk--O--zz";
        try {
            dataflashSession(parseDataflash(copterWithUnits(u)));
            ADD_FAILURE() << "accepted";
        } catch (const DataflashError& e) {
            EXPECT_NE(std::string(e.what()).find("IMU.AccX is in deg/s"), std::string::npos)
                << e.what();
        }
    }
}

// After a level calibration ArduPilot reads level while its board is tilted: AHRS_TRIM_X/Y
// turn its attitude (ATT) from the board's frame, the IMU's, into the vehicle's. The reference
// was ATT as it stands, and a filter on the IMU was scored off by the trim. The trim here is what
// ArduPilot's level calibration makes of the tilted board's accelerometer
// (AP_InertialSensor::_calculate_trim: x = atan2(-ay, -az), y = atan2(ax, |(ay, az)|)), not the
// rotation the reader applies.
TEST(Dataflash, TheReferenceIsTheBoardsAttitudeNotTheTrimmedVehicles) {
    const Quat tilt = quatFromEuler({1.7 * kDeg, -1.1 * kDeg, 0.0});  // the board on the frame
    const Vec3 level_reading = tilt.conjugate() * Vec3(0.0, 0.0, -9.80665);  // FRD, at rest
    const double trim_x = std::atan2(-level_reading.y(), -level_reading.z());
    const double trim_y =
        std::atan2(level_reading.x(), std::hypot(level_reading.y(), level_reading.z()));
    DataflashWriter w;
    defineArduPilot4(w);
    w.add("PARM", {0.0, std::string("AHRS_TRIM_X"), 0.0, 0.0});  // before the calibration
    w.add("PARM", {0.0, std::string("AHRS_TRIM_X"), trim_x, 0.0});
    w.add("PARM", {0.0, std::string("AHRS_TRIM_Y"), trim_y, 0.0});
    w.add("PARM", {0.0, std::string("COMPASS_DEC"), 0.0, 0.0});
    w.add("PARM", {0.0, std::string("COMPASS_AUTODEC"), 0.0, 0.0});
    // The vehicle level, heading 100 deg (ATT reads that), the board tilted on it.
    const Quat vehicle = quatFromEuler({0.0, 0.0, 100.0 * kDeg});
    const Quat board = vehicle * tilt;
    const Vec3 specific_force = board.conjugate() * Vec3(0.0, 0.0, -9.80665);
    for (int k = 0; k < 400; ++k) {
        const double t = 1.0 + k / 400.0;
        imu(w, t, 0, Vec3::Zero(), specific_force, 30.0);
        if (k % 40 == 0) att(w, t, eulerFromQuat(vehicle));
    }
    FlightLogReport report;
    const Session s = dataflashSession(parseDataflash(w.bytes()), &report);
    ASSERT_EQ(s.reference.size(), s.samples.size());
    const Quat& ref = s.reference[200];
    EXPECT_LT(orientationError(ref, board).inclination_rad, 0.01 * kDeg)
        << "off by " << orientationError(ref, board).inclination_rad / kDeg << " deg";
    // What the reference says gravity looks like on the board is what its accelerometer read.
    const Vec3 predicted = ref.conjugate() * Vec3(0.0, 0.0, -9.80665);
    EXPECT_LT((predicted - s.samples[200].acc_mps2).norm(), 2e-3);
    const std::string notes = *s.findMetadata("import");
    EXPECT_NE(notes.find("AHRS_TRIM_X"), std::string::npos) << notes;
    EXPECT_NE(notes.find("AHRS_TRIM_X changed during the log"), std::string::npos) << notes;
}
