// SPDX-License-Identifier: GPL-3.0-or-later
// The ULog reader on logs written here record by record (every record type, both magnetometer
// layouts, multi-instance topics), on the three real PX4 logs, truncated and with flipped
// bytes; and .tlog through the project's own MAVLink encoder.
#include <gtest/gtest.h>

#include <algorithm>

#include <cstring>
#include <fstream>
#include <numbers>
#include <random>

#include "imuwb/flightlog/flight_log_session.h"
#include "imuwb/frames.h"
#include "imuwb/orientation_error.h"
#include "imuwb/protocol/mavlink.h"

using namespace imuwb;
using namespace imuwb::flightlog;

namespace {

using Bytes = std::vector<std::uint8_t>;

// Writes ULog by the specification, for the tests.
class UlogWriter {
  public:
    UlogWriter() {
        bytes_ = {'U', 'L', 'o', 'g', 0x01, 0x12, 0x35, 1};
        put64(bytes_, 1000);
    }
    void message(char type, const Bytes& payload) {
        Bytes m;
        m.push_back(static_cast<std::uint8_t>(payload.size()));
        m.push_back(static_cast<std::uint8_t>(payload.size() >> 8));
        m.push_back(static_cast<std::uint8_t>(type));
        m.insert(m.end(), payload.begin(), payload.end());
        bytes_.insert(bytes_.end(), m.begin(), m.end());
    }
    void text(char type, const std::string& s) { message(type, Bytes(s.begin(), s.end())); }
    void keyed(char type, const std::string& key, const Bytes& value, int prefix = -1) {
        Bytes p;
        if (prefix >= 0) p.push_back(static_cast<std::uint8_t>(prefix));
        p.push_back(static_cast<std::uint8_t>(key.size()));
        p.insert(p.end(), key.begin(), key.end());
        p.insert(p.end(), value.begin(), value.end());
        message(type, p);
    }
    void subscribe(std::uint16_t id, std::uint8_t multi, const std::string& name) {
        Bytes p = {multi, static_cast<std::uint8_t>(id), static_cast<std::uint8_t>(id >> 8)};
        p.insert(p.end(), name.begin(), name.end());
        message('A', p);
    }
    void data(std::uint16_t id, const Bytes& fields) {
        Bytes p = {static_cast<std::uint8_t>(id), static_cast<std::uint8_t>(id >> 8)};
        p.insert(p.end(), fields.begin(), fields.end());
        message('D', p);
    }
    static void put64(Bytes& b, std::uint64_t v) {
        for (int i = 0; i < 8; ++i) b.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
    }
    static void putF(Bytes& b, float f) {
        std::uint32_t u;
        std::memcpy(&u, &f, 4);
        for (int i = 0; i < 4; ++i) b.push_back(static_cast<std::uint8_t>(u >> (8 * i)));
    }
    Bytes& bytes() { return bytes_; }

  private:
    Bytes bytes_;
};

// A 2 s log at 100 Hz: a level board turning at 0.1 rad/s about down, the field (0.2, 0, 0.4)
// gauss in NED; `old_layout` puts the magnetometer in sensor_combined.
Bytes syntheticLog(bool old_layout) {
    UlogWriter w;
    Bytes flags(40, 0);
    w.message('B', flags);
    w.text('F', "vec3:float x;float y;float z;");
    w.text('F', std::string("sensor_combined:uint64_t timestamp;float[3] gyro_rad;") +
                    "float[3] accelerometer_m_s2;" +
                    (old_layout ? "float[3] magnetometer_ga;" : "") + "uint8_t[3] _padding0;");
    w.text('F', "vehicle_magnetometer:uint64_t timestamp;float[3] magnetometer_ga;");
    w.text('F', "vehicle_attitude:uint64_t timestamp;float[4] q;");
    w.text('F', "nested_example:uint64_t timestamp;vec3 v;vec3[2] pair;");
    w.keyed('I', "char[9] sys_name", {'T', 'e', 's', 't', 'B', 'o', 'a', 'r', 'd'});
    w.keyed('M', "char[5] perf", {'h', 'e', 'l', 'l', 'o'}, 0);
    w.keyed('M', "char[6] perf", {' ', 'w', 'o', 'r', 'l', 'd'}, 1);
    Bytes p;
    UlogWriter::putF(p, 0.25f);
    w.keyed('P', "float CAL_MAG0_XOFF", p);
    w.keyed('Q', "float CAL_MAG0_XOFF", p, 1);
    w.text('X', "a record type from the future");
    w.subscribe(0, 0, "sensor_combined");
    if (!old_layout) {
        w.subscribe(1, 0, "vehicle_magnetometer");
        w.subscribe(4, 1, "vehicle_magnetometer");  // a second instance
    }
    w.subscribe(2, 0, "vehicle_attitude");
    w.subscribe(3, 0, "nested_example");
    for (int k = 0; k <= 200; ++k) {
        const double t = 0.01 * k;
        const std::uint64_t us = 5'000'000 + static_cast<std::uint64_t>(k) * 10'000;
        const double yaw = 0.1 * t;
        // The field in body axes for a level board at this yaw.
        const float mx = static_cast<float>(0.2 * std::cos(yaw)),
                    my = static_cast<float>(-0.2 * std::sin(yaw));
        Bytes d;
        UlogWriter::put64(d, us);
        for (const float f : {0.0f, 0.0f, 0.1f, 0.0f, 0.0f, -9.81f}) UlogWriter::putF(d, f);
        if (old_layout)
            for (const float f : {mx, my, 0.4f}) UlogWriter::putF(d, f);
        w.data(0, d);  // trailing padding left out, as the logger does
        if (!old_layout && k % 4 == 0) {
            Bytes m;
            UlogWriter::put64(m, us);
            for (const float f : {mx, my, 0.4f}) UlogWriter::putF(m, f);
            w.data(1, m);
            w.data(4, m);
        }
        if (k % 2 == 0) {
            Bytes a;
            UlogWriter::put64(a, us);
            for (const float f : {static_cast<float>(std::cos(yaw / 2)), 0.0f, 0.0f,
                                  static_cast<float>(std::sin(yaw / 2))})
                UlogWriter::putF(a, f);
            w.data(2, a);
        }
        if (k == 100) {
            Bytes n;
            UlogWriter::put64(n, us);
            for (int i = 0; i < 9; ++i) UlogWriter::putF(n, static_cast<float>(i));
            w.data(3, n);
            Bytes l = {'6'};
            UlogWriter::put64(l, us);
            const std::string msg = "armed";
            l.insert(l.end(), msg.begin(), msg.end());
            w.message('L', l);
            Bytes c = {'4', 7, 0};
            UlogWriter::put64(c, us);
            c.insert(c.end(), msg.begin(), msg.end());
            w.message('C', c);
            w.message('S', {0x2F, 0x73, 0x13, 0x20, 0x25, 0x0C, 0xBB, 0x12});
            w.message('O', {50, 0});
        }
    }
    w.message('R', {3, 0});
    return w.bytes();
}

Bytes fileBytes(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    return Bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

const std::string kShared = std::string(IMUWB_SHARED_DIR) + "/datasets/px4-ulog/";

// A ground station's .tlog: each frame after its u64 big-endian arrival time [us], 1 ms apart.
class TlogWriter {
  public:
    void record(protocol::mavlink::Frame f) {
        f.sequence = sequence_++;
        for (int i = 7; i >= 0; --i) bytes_.push_back(static_cast<std::uint8_t>(us_ >> (8 * i)));
        const auto frame = protocol::mavlink::encode(f);
        bytes_.insert(bytes_.end(), frame.begin(), frame.end());
        us_ += 1000;
    }
    void heartbeat(std::uint8_t autopilot) {
        protocol::mavlink::Frame hb;
        hb.message = protocol::mavlink::kHeartbeat;
        hb.payload.assign(9, 0);
        hb.payload[5] = autopilot;
        record(hb);
    }
    void parameter(const std::string& name, float value, std::uint8_t param_type,
                   std::uint8_t system = 1) {
        protocol::mavlink::Frame pv;
        pv.system = system;
        pv.message = protocol::mavlink::kParamValue;
        pv.payload.assign(25, 0);
        protocol::mavlink::putF32(pv.payload, 0, value);
        std::copy(name.begin(), name.end(), pv.payload.begin() + 8);
        pv.payload[24] = param_type;
        record(pv);
    }
    // RAW_IMU at 100 Hz by the board's clock, the board at rest, sample `k`.
    void rawImu(int k) {
        protocol::mavlink::Frame imu;
        imu.message = protocol::mavlink::kRawImu;
        protocol::mavlink::putU64(imu.payload, 0, static_cast<std::uint64_t>(k) * 10'000);
        protocol::mavlink::putI16(imu.payload, 12, -1000);
        record(imu);
    }
    const Bytes& bytes() const { return bytes_; }

  private:
    Bytes bytes_;
    std::uint64_t us_ = 1'700'000'000'000'000ull;
    std::uint8_t sequence_ = 0;
};

}  // namespace

TEST(Ulog, ReadsEveryRecordType) {
    const UlogLog log = parseUlog(syntheticLog(false));
    EXPECT_TRUE(log.problems.empty()) << log.problems.front().what;
    EXPECT_EQ(log.version, 1);
    EXPECT_EQ(log.start_us, 1000u);
    EXPECT_EQ(log.incompat_flags.size(), 8u);
    EXPECT_EQ(log.info.at("sys_name"), "TestBoard");
    ASSERT_EQ(log.multi_info.at("perf").size(), 1u);
    EXPECT_EQ(log.multi_info.at("perf")[0], "hello world");  // continued
    EXPECT_FLOAT_EQ(static_cast<float>(log.parameters.at("CAL_MAG0_XOFF")), 0.25f);
    EXPECT_FLOAT_EQ(static_cast<float>(log.default_parameters.at("CAL_MAG0_XOFF")), 0.25f);
    EXPECT_EQ(log.unknown_messages, 1u);
    EXPECT_EQ(log.syncs, 1u);
    ASSERT_EQ(log.dropouts.size(), 1u);
    EXPECT_EQ(log.dropouts[0].second, 50);
    ASSERT_EQ(log.strings.size(), 2u);
    EXPECT_EQ(log.strings[0].text, "armed");
    EXPECT_EQ(log.strings[1].tag.value_or(0), 7);
    // Nested types and arrays of them.
    const auto nested = log.topic("nested_example");
    ASSERT_EQ(nested.size(), 1u);
    ASSERT_EQ(nested[0]->data.size(), 1u);
    const auto ref = log.field(*nested[0]->format, "pair[1].y");
    ASSERT_TRUE(ref);
    EXPECT_EQ(log.value(nested[0]->data[0], *ref), 7.0);
    EXPECT_EQ(log.value(nested[0]->data[0], *log.field(*nested[0]->format, "v.z")), 2.0);
    EXPECT_FALSE(log.field(*nested[0]->format, "pair[2].x"));
    // Multi-instance.
    const auto mags = log.topic("vehicle_magnetometer");
    ASSERT_EQ(mags.size(), 2u);
    EXPECT_EQ(mags[1]->multi_id, 1);
    EXPECT_EQ(mags[0]->data.size(), mags[1]->data.size());
}

// vehicle_magnetometer runs slower than the IMU (25 Hz here, 2 Hz in real logs): each reading
// goes on one sample, the samples between have none (zero), nothing is made up between them.
TEST(Ulog, MagnetometerReadingsStayOnTheirOwnSamples) {
    FlightLogReport report_new, report_old;
    const Session a = ulogSession(parseUlog(syntheticLog(false)), &report_new);
    const Session b = ulogSession(parseUlog(syntheticLog(true)), &report_old);
    ASSERT_EQ(a.samples.size(), 201u);
    ASSERT_EQ(b.samples.size(), 201u);
    for (std::size_t i = 0; i < a.samples.size(); ++i) {
        // The old layout has the field in every sensor_combined message.
        EXPECT_NEAR(b.samples[i].mag_uT.z(), 40.0, 1e-4);
        if (i % 4 == 0) {
            EXPECT_NEAR((a.samples[i].mag_uT - b.samples[i].mag_uT).norm(), 0.0, 1e-4) << i;
        } else {
            EXPECT_EQ(a.samples[i].mag_uT, Vec3::Zero()) << i;
        }
    }
    EXPECT_NE(report_new.notes[0].find("51 readings"), std::string::npos) << report_new.notes[0];
    EXPECT_NEAR(a.samples[200].t_s, 2.0, 1e-9);
    EXPECT_NE(report_new.notes[0].find("vehicle_magnetometer"), std::string::npos);
    EXPECT_NE(report_old.notes[0].find("sensor_combined.magnetometer_ga"), std::string::npos);
    // The reference is slerped between 50 Hz attitudes: yaw = 0.1 t.
    ASSERT_EQ(a.reference.size(), a.samples.size());
    EXPECT_NEAR(eulerFromQuat(a.reference[101]).yaw_rad, 0.101, 1e-6);
    EXPECT_TRUE(isMissing(a.reference[200]) == false);
}

TEST(Ulog, RealLogsMapToSessions) {
    for (const char* name : {"sample_log_small.ulg", "sample_px4_events.ulg",
                             "sample_logging_tagged_and_default_params.ulg"}) {
        const UlogLog log = readUlog(kShared + name);
        EXPECT_TRUE(log.problems.empty()) << name << ": " << log.problems.front().what;
        const Session s = ulogSession(log);
        EXPECT_GT(s.samples.size(), 1000u) << name;
        EXPECT_EQ(s.reference.size(), s.samples.size()) << name;
        // A PX4 board at rest on the ground reads about -9.8 m/s^2 on z (FRD).
        EXPECT_NEAR(s.samples[10].acc_mps2.z(), -9.8, 0.6) << name;
        std::size_t readings = 0;
        for (const ImuSample& smp : s.samples) readings += smp.mag_uT.norm() > 15.0;
        // Every reading once; one before the first or after the last IMU sample has no sample.
        const std::size_t logged = log.topic("vehicle_magnetometer").front()->data.size();
        EXPECT_LE(readings, logged) << name;
        EXPECT_GE(readings + 2, logged) << name;
        const std::vector<StoredParameter> stored = calibrationParameters(log);
        EXPECT_FALSE(stored.empty()) << name;
        // The readings' corrections go with the session, the same as logCorrections() of the
        // log's parameters; each sensor is said, "none" too.
        for (const char* sensor : {"magnetometer", "accelerometer", "gyroscope"}) {
            EXPECT_EQ(loggedCorrections(s, sensor), logCorrections(stored, sensor)) << name;
            EXPECT_NE(s.findMetadata(loggedCorrectionsKey(sensor)), nullptr) << name << sensor;
        }
        // A new user's walk: the board's rotation and level trims were not among them, though
        // the calibration holds only in the frame they give (an int32 and three floats).
        for (const auto& [param, integer] :
             std::vector<std::pair<std::string, bool>>{{"SENS_BOARD_ROT", true},
                                                       {"SENS_BOARD_X_OFF", false},
                                                       {"SENS_BOARD_Y_OFF", false},
                                                       {"SENS_BOARD_Z_OFF", false}}) {
            const auto it = std::find_if(stored.begin(), stored.end(),
                                         [&](const StoredParameter& p) { return p.name == param; });
            ASSERT_NE(it, stored.end()) << name << ": " << param;
            EXPECT_EQ(it->integer, integer) << name << ": " << param;
        }
    }
    const Session sil =
        ulogSession(readUlog(kShared + "sample_logging_tagged_and_default_params.ulg"));
    EXPECT_EQ(sil.truth.size(), sil.samples.size());  // vehicle_attitude_groundtruth
}

// PX4's calibration slot 0 need not hold the sensor the log's instance 0 came from (CAL_MAGn_ID
// says which device a slot holds): a correction in any slot counts.
TEST(LogCorrections, EveryPx4SlotCounts) {
    const std::vector<StoredParameter> stored = {{"CAL_MAG0_XOFF", 0.0, false},
                                                 {"CAL_MAG1_YOFF", 0.3, false},
                                                 {"CAL_ACC2_ZSCALE", 1.01, false},
                                                 {"CAL_GYRO0_XOFF", 0.0, false},
                                                 {"CAL_GYRO3_ZOFF", -0.01, false}};
    EXPECT_EQ(logCorrections(stored, "magnetometer"),
              std::vector<std::string>{"CAL_MAG1_YOFF=0.3"});
    EXPECT_EQ(logCorrections(stored, "accelerometer"),
              std::vector<std::string>{"CAL_ACC2_ZSCALE=1.01"});
    EXPECT_EQ(logCorrections(stored, "gyroscope"),
              std::vector<std::string>{"CAL_GYRO3_ZOFF=-0.01"});
}

// Issue 13, point 4: the IMU's temperature from sensor_gyro (a real board on the bench reads
// 40.0-40.4 deg C), held onto the samples after the first reading.
TEST(Ulog, TemperatureFromSensorGyro) {
    const Session s = ulogSession(readUlog(kShared + "sample_log_small.ulg"));
    std::size_t with = 0;
    for (const ImuSample& smp : s.samples)
        if (smp.hasTemperature()) {
            ++with;
            EXPECT_GT(smp.temp_C, 39.5);
            EXPECT_LT(smp.temp_C, 41.0);
        }
    EXPECT_GT(with, s.samples.size() * 8 / 10);
    EXPECT_FALSE(s.samples.front().hasTemperature());  // before the first reading
}

// Truncated at every 997th byte: never a crash, the samples up to the cut, and a report.
TEST(Ulog, TruncatedAtEvery997thByte) {
    const Bytes full = fileBytes(kShared + "sample_log_small.ulg");
    ASSERT_GT(full.size(), 100000u);
    std::size_t previous_data = 0;
    for (std::size_t cut = 16; cut < full.size(); cut += 997) {
        const UlogLog log =
            parseUlog(Bytes(full.begin(), full.begin() + static_cast<std::ptrdiff_t>(cut)));
        std::size_t data = 0;
        for (const auto& [id, s] : log.subscriptions) data += s.data.size();
        EXPECT_GE(data, previous_data);  // what was valid up to the damage is kept
        previous_data = data;
    }
    EXPECT_THROW(parseUlog(Bytes(full.begin(), full.begin() + 10)), UlogError);
}

TEST(Ulog, RandomByteFlipsAreReportedNotFatal) {
    const Bytes full = fileBytes(kShared + "sample_logging_tagged_and_default_params.ulg");
    std::mt19937 rng(5);
    for (int trial = 0; trial < 20; ++trial) {
        Bytes damaged = full;
        for (int k = 0; k < 50; ++k) {
            const std::size_t at = 16 + rng() % (damaged.size() - 16);
            damaged[at] = static_cast<std::uint8_t>(damaged[at] ^ (1 + rng() % 255));
        }
        const UlogLog log = parseUlog(damaged);
        EXPECT_FALSE(log.problems.empty());
        try {
            (void)ulogSession(log);
        } catch (const UlogError&) {
            // a flip that broke sensor_combined's format or subscription: a clear error
        }
    }
}

TEST(Tlog, RoundTripsThroughTheProjectsMavlinkEncoder) {
    namespace mv = protocol::mavlink;
    Bytes tlog;
    for (int k = 0; k < 100; ++k) {
        const std::uint64_t us = 1'700'000'000'000'000ull + static_cast<std::uint64_t>(k) * 10'000;
        auto stamp = [&] {
            for (int i = 7; i >= 0; --i) tlog.push_back(static_cast<std::uint8_t>(us >> (8 * i)));
        };
        mv::Frame imu;
        imu.message = mv::kRawImu;
        imu.sequence = static_cast<std::uint8_t>(2 * k);
        mv::putU64(imu.payload, 0, static_cast<std::uint64_t>(k) * 10'000);
        mv::putI16(imu.payload, 12, -1000);                         // zacc -1000 mG
        mv::putI16(imu.payload, 14, static_cast<std::int16_t>(k));  // xgyro mrad/s
        mv::putI16(imu.payload, 20, 200);                           // xmag 20 uT
        stamp();
        const auto a = mv::encode(imu);
        tlog.insert(tlog.end(), a.begin(), a.end());
        mv::Frame att;
        att.message = mv::kAttitude;
        att.sequence = static_cast<std::uint8_t>(2 * k + 1);
        mv::putU32(att.payload, 0, static_cast<std::uint32_t>(k * 10));
        mv::putF32(att.payload, 12, 0.5f);  // yaw
        stamp();
        const auto b = mv::encode(att);
        tlog.insert(tlog.end(), b.begin(), b.end());
    }
    FlightLogReport report;
    const Session s = tlogSession(tlog, "test.tlog", &report);
    ASSERT_EQ(s.samples.size(), 100u);
    EXPECT_NEAR(s.samples[50].acc_mps2.z(), -kStandardGravity_mps2, 1e-9);
    EXPECT_NEAR(s.samples[50].gyro_radps.x(), 0.050, 1e-12);
    EXPECT_NEAR(s.samples[50].mag_uT.x(), 20.0, 1e-12);
    EXPECT_NEAR(s.samples[50].t_s, 0.5, 1e-9);
    ASSERT_EQ(s.reference.size(), 100u);
    // The first ATTITUDE has the first sample's time: by the autopilot's clock it is that
    // sample's reference, although it arrived after it.
    EXPECT_NEAR(eulerFromQuat(s.reference[0]).yaw_rad, 0.5, 1e-6);
    EXPECT_NEAR(eulerFromQuat(s.reference[50]).yaw_rad, 0.5, 1e-6);
    EXPECT_NE(report.notes[0].find("200 frames, 0 rejected, 0 samples lost"), std::string::npos)
        << report.notes[0];
    // An autopilot sends its IMU corrected, and a telemetry log holds no parameters.
    for (const char* sensor : {"magnetometer", "accelerometer", "gyroscope"}) {
        const std::vector<std::string> by = loggedCorrections(s, sensor);
        ASSERT_EQ(by.size(), 1u) << sensor;
        EXPECT_NE(by[0].find("a telemetry log does not carry"), std::string::npos) << by[0];
    }
}

// A user's walk: Mission Planner's .tlog of an ArduPilot board (it downloads the parameters when
// it connects) was taken as corrected by an unknown calibration, and one of a board whose
// calibration is the identity could not be exported at all. PARAM_VALUE in the log says by what.
TEST(Tlog, TheParametersItCarriesSayWhatCorrectedTheReadings) {
    namespace mv = protocol::mavlink;
    auto tlogWith = [](const std::vector<std::pair<std::string, float>>& parameters,
                       std::uint8_t autopilot, std::uint8_t param_type, std::uint8_t system) {
        TlogWriter tlog;
        tlog.heartbeat(autopilot);
        for (const auto& [name, value] : parameters)
            tlog.parameter(name, value, param_type, system);
        for (int k = 0; k < 60; ++k) tlog.rawImu(k);
        return tlog.bytes();
    };
    constexpr std::uint8_t kReal32 = 9, kInt32 = 6;
    const Session offsets = tlogSession(
        tlogWith({{"COMPASS_OFS_X", 50.0f}, {"INS_ACCOFFS_X", 0.0f}, {"INS_GYROFFS_Z", -0.004f}},
                 mv::kAutopilotArduPilot, kReal32, 1),
        "mp.tlog", nullptr);
    EXPECT_EQ(loggedCorrections(offsets, "magnetometer"),
              std::vector<std::string>{"COMPASS_OFS_X=50"});
    EXPECT_TRUE(loggedCorrections(offsets, "accelerometer").empty());
    EXPECT_EQ(loggedCorrections(offsets, "gyroscope"),
              std::vector<std::string>{"INS_GYROFFS_Z=-0.004"});
    // 16 characters fill param_id with no terminator.
    const Session long_name =
        tlogSession(tlogWith({{"COMPASS_OFS_XYZW", 1.0f}, {"COMPASS_OFS_Y", 0.0f}},
                             mv::kAutopilotArduPilot, kReal32, 1),
                    "long.tlog", nullptr);
    EXPECT_TRUE(loggedCorrections(long_name, "magnetometer").empty());
    // PX4 sends an integer's bytes in the float field: TC_G_ENABLE = 1 is not a tiny float.
    float enabled_bits = 0.0f;
    const std::int32_t one = 1;
    std::memcpy(&enabled_bits, &one, sizeof one);
    const Session px4 =
        tlogSession(tlogWith({{"TC_G_ENABLE", enabled_bits}}, mv::kAutopilotPx4, kInt32, 1),
                    "qgc.tlog", nullptr);
    EXPECT_EQ(loggedCorrections(px4, "gyroscope"), std::vector<std::string>{"TC_G_ENABLE=1"});
    // Another vehicle's parameters say nothing of this one's: without its own, as before.
    const Session other =
        tlogSession(tlogWith({{"COMPASS_OFS_X", 50.0f}}, mv::kAutopilotArduPilot, kReal32, 2),
                    "two.tlog", nullptr);
    ASSERT_EQ(loggedCorrections(other, "magnetometer").size(), 1u);
    EXPECT_NE(loggedCorrections(other, "magnetometer")[0].find("a telemetry log does not carry"),
              std::string::npos);
}

// ArduPilot's ATTITUDE is the vehicle's, its IMU the board's: AHRS_TRIM_X/Y from the parameters
// a .tlog carries turn the reference into the board's frame (as a DataFlash log's ATT,
// Dataflash.TheReferenceIsTheBoardsAttitudeNotTheTrimmedVehicles).
TEST(Tlog, TheReferenceIsTurnedByTheTrimItsParametersCarry) {
    namespace mv = protocol::mavlink;
    TlogWriter tlog;
    tlog.heartbeat(mv::kAutopilotArduPilot);
    tlog.parameter("AHRS_TRIM_X", 0.03f, 9);  // REAL32
    for (int k = 0; k < 60; ++k) {
        tlog.rawImu(k);
        mv::Frame att;
        att.message = mv::kAttitude;
        mv::putU32(att.payload, 0, static_cast<std::uint32_t>(k * 10));
        mv::putF32(att.payload, 12, 0.5f);  // yaw; the vehicle level
        tlog.record(att);
    }
    FlightLogReport report;
    const Session s = tlogSession(tlog.bytes(), "mp.tlog", &report);
    ASSERT_EQ(s.reference.size(), s.samples.size());
    const Quat board = quatFromEuler({0.0, 0.0, 0.5}) * quatFromEuler({0.03, 0.0, 0.0});
    EXPECT_LT(orientationError(s.reference[30], board).total_rad, 1e-6);
    bool noted = false;
    for (const std::string& n : report.notes) noted = noted || n.find("AHRS_TRIM_X") != n.npos;
    EXPECT_TRUE(noted);
}
