// SPDX-License-Identifier: GPL-3.0-or-later
// Writes a seed corpus for each fuzz target: short streams from the encoders, so the fuzzer
// starts from valid frames instead of having to find a CRC by chance; for the ULog reader, the
// first 64 KiB of each real log in ULOG_DIR (../shared/datasets/px4-ulog, read, not copied in);
// for the DataFlash reader, short logs with ArduPilot 4's and older layouts.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numbers>

#include "dataflash_writer.h"
#include "imuwb/protocol/encoder.h"
#include "imuwb/protocol/motioncal_packet.h"

int main(int argc, char** argv) {
    if (argc != 2 && argc != 3) {
        std::fprintf(stderr, "usage: make_seed_corpus DIR [ULOG_DIR]\n");
        return 2;
    }
    const std::filesystem::path ulog_dir = std::filesystem::path(argv[1]) / "ulog";
    std::filesystem::create_directories(ulog_dir);
    if (argc == 3 && std::filesystem::is_directory(argv[2]))
        for (const auto& entry : std::filesystem::directory_iterator(argv[2])) {
            if (entry.path().extension() != ".ulg") continue;
            std::ifstream in(entry.path(), std::ios::binary);
            std::string head(64 * 1024, '\0');
            in.read(head.data(), static_cast<std::streamsize>(head.size()));
            head.resize(static_cast<std::size_t>(in.gcount()));
            std::ofstream(ulog_dir / entry.path().filename(), std::ios::binary) << head;
        }
    using namespace imuwb;
    for (const char* format :
         {"native", "ascii", "motioncal", "mavlink", "vectornav", "xsens", "ximu3"}) {
        const std::filesystem::path dir = std::filesystem::path(argv[1]) / format;
        std::filesystem::create_directories(dir);
        for (int seed = 0; seed < 4; ++seed) {
            std::string stream(1, static_cast<char>(seed * 37));  // the split byte
            for (int k = 0; k < 3 + seed; ++k) {
                protocol::WireSample w;
                w.sequence = static_cast<std::uint32_t>(k);
                w.sample.t_s = 0.01 * k;
                w.sample.acc_mps2 = Vec3(0.1 * k, -0.2, -9.8);
                w.sample.gyro_radps = Vec3(0.01, 0.02 * seed, -0.03);
                w.sample.mag_uT = Vec3(20.0, -5.0, 40.0 + k);
                if (seed % 2) w.reference = Quat(Eigen::AngleAxisd(0.1 * k, Vec3::UnitZ()));
                const auto bytes = protocol::encodeSample(format, w);
                stream.append(bytes.begin(), bytes.end());
            }
            std::ofstream(dir / ("seed" + std::to_string(seed)), std::ios::binary) << stream;
        }
    }
    // DataFlash: ArduPilot 4's IMU (two instances), MAG and ATT, PARM and MSG; and a log of
    // the layout before 4.0 (no instance column, the time in milliseconds).
    const std::filesystem::path dataflash = std::filesystem::path(argv[1]) / "dataflash";
    std::filesystem::create_directories(dataflash);
    {
        test::DataflashWriter w;
        imuwb::test::defineArduPilot4(w);
        w.add("MSG", {0.0, std::string("ArduCopter V4.5.7")});
        w.add("PARM", {0.0, std::string("COMPASS_DEC"), 0.1, 0.0});
        for (int k = 0; k < 8; ++k) {
            const double us = 1e6 + 2500.0 * k;
            for (int i = 0; i < 2; ++i)
                w.add("IMU", {us, double(i), 0.01, -0.02, 0.3, 0.1, 0.2, -9.8, 0.0, 0.0, 40.0, 1.0,
                              1.0, 400.0, 400.0});
            if (k % 2 == 0) {
                w.add("MAG", {us, 0.0, 180.0, -40.0, 420.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, us});
                w.add("ATT", {us, 0.0, 1.5, 0.0, -2.0, 0.0, 90.0 + k, 0.0, 0.0, 3.0});
            }
        }
        std::ofstream(dataflash / "ardupilot4", std::ios::binary)
            .write(reinterpret_cast<const char*>(w.bytes().data()),
                   static_cast<std::streamsize>(w.bytes().size()));
    }
    {
        test::DataflashWriter w;
        w.fmt(70, "IMU", "IffffffIIf", "TimeMS,GyrX,GyrY,GyrZ,AccX,AccY,AccZ,ErrG,ErrA,Temp");
        w.fmt(72, "MAG", "Ihhhhhhhhh", "TimeMS,MagX,MagY,MagZ,OfsX,OfsY,OfsZ,MOfsX,MOfsY,MOfsZ");
        for (int k = 0; k < 6; ++k) {
            w.add("IMU", {5000.0 + 20.0 * k, 0.01, 0.02, 0.03, 0.0, 0.0, -9.8, 0.0, 0.0, 30.0});
            w.add("MAG", {5000.0 + 20.0 * k, 200.0, 0.0, 400.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0});
        }
        std::ofstream(dataflash / "before_4_0", std::ios::binary)
            .write(reinterpret_cast<const char*>(w.bytes().data()),
                   static_cast<std::streamsize>(w.bytes().size()));
    }
    // MotionCal's packet, and a board's echo of it.
    const std::filesystem::path packets = std::filesystem::path(argv[1]) / "motioncal_packet";
    std::filesystem::create_directories(packets);
    protocol::MotionCalValues v;
    v.hard_iron_uT = Vec3(12.5, -3.25, 40.0);
    v.field_uT = 48.5;
    v.soft_iron << 1.02, 0.01, -0.02, 0.01, 0.98, 0.005, -0.02, 0.005, 1.0;
    const auto packet = protocol::encodeMotionCalPacket(v);
    std::ofstream(packets / "packet", std::ios::binary)
        .write(reinterpret_cast<const char*>(packet.data()),
               static_cast<std::streamsize>(packet.size()));
    std::ofstream(packets / "echo", std::ios::binary)
        << "Cal1:0.000,0.000,0.000,0.000,0.000,0.000,12.500,-3.250,40.000,48.500\n"
           "Cal2:1.0200,0.0100,-0.0200,0.0100,0.9800,0.0050,-0.0200,0.0050,1.0000";
    return 0;
}
