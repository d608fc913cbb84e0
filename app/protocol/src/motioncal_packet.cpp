// SPDX-License-Identifier: GPL-3.0-or-later
#include "imuwb/protocol/motioncal_packet.h"

#include <bit>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <sstream>
#include <vector>

namespace imuwb::protocol {

std::uint16_t crc16Modbus(std::span<const std::uint8_t> bytes) {
    std::uint16_t crc = 0xFFFF;
    for (const std::uint8_t b : bytes) {
        crc ^= b;
        for (int i = 0; i < 8; ++i)
            crc = (crc & 1) ? static_cast<std::uint16_t>((crc >> 1) ^ 0xA001)
                            : static_cast<std::uint16_t>(crc >> 1);
    }
    return crc;
}

std::array<std::uint8_t, kMotionCalPacketBytes> encodeMotionCalPacket(const MotionCalValues& m) {
    const double values[16] = {0.0,
                               0.0,
                               0.0,
                               0.0,
                               0.0,
                               0.0,
                               m.hard_iron_uT.x(),
                               m.hard_iron_uT.y(),
                               m.hard_iron_uT.z(),
                               m.field_uT,
                               m.soft_iron(0, 0),
                               m.soft_iron(1, 1),
                               m.soft_iron(2, 2),
                               m.soft_iron(0, 1),
                               m.soft_iron(0, 2),
                               m.soft_iron(1, 2)};
    std::array<std::uint8_t, kMotionCalPacketBytes> packet{};
    packet[0] = 117;
    packet[1] = 84;
    for (int i = 0; i < 16; ++i) {
        const auto bits = std::bit_cast<std::uint32_t>(static_cast<float>(values[i]));
        for (int k = 0; k < 4; ++k)
            packet[static_cast<std::size_t>(2 + 4 * i + k)] =
                static_cast<std::uint8_t>(bits >> (8 * k));
    }
    const std::uint16_t crc = crc16Modbus(std::span(packet.data(), 66));
    packet[66] = static_cast<std::uint8_t>(crc & 0xFF);
    packet[67] = static_cast<std::uint8_t>(crc >> 8);
    return packet;
}

std::optional<MotionCalValues> decodeMotionCalPacket(std::span<const std::uint8_t> p) {
    if (p.size() != kMotionCalPacketBytes || p[0] != 117 || p[1] != 84 || crc16Modbus(p) != 0)
        return std::nullopt;
    float v[16];
    for (int i = 0; i < 16; ++i) {
        std::uint32_t bits = 0;
        for (int k = 0; k < 4; ++k)
            bits |= static_cast<std::uint32_t>(p[static_cast<std::size_t>(2 + 4 * i + k)])
                    << (8 * k);
        v[i] = std::bit_cast<float>(bits);
    }
    MotionCalValues m;
    m.hard_iron_uT = Vec3(v[6], v[7], v[8]);
    m.field_uT = v[9];
    m.soft_iron << v[10], v[13], v[14], v[13], v[11], v[15], v[14], v[15], v[12];
    return m;
}

std::optional<MotionCalValues> parseMotionCalEcho(const std::string& cal1,
                                                  const std::string& cal2) {
    auto numbers = [](const std::string& line, const char* prefix, std::size_t count) {
        std::vector<double> out;
        if (line.rfind(prefix, 0) != 0) return out;
        std::string rest = line.substr(std::strlen(prefix));
        for (char& c : rest)
            if (c == ',') c = ' ';
        std::istringstream in(rest);
        double x;
        while (in >> x) out.push_back(x);
        if (out.size() != count || !in.eof()) out.clear();
        return out;
    };
    const std::vector<double> a = numbers(cal1, "Cal1:", 10), b = numbers(cal2, "Cal2:", 9);
    if (a.empty() || b.empty()) return std::nullopt;
    for (const double x : a)
        if (!std::isfinite(x)) return std::nullopt;
    for (const double x : b)
        if (!std::isfinite(x)) return std::nullopt;
    MotionCalValues m;
    m.hard_iron_uT = Vec3(a[6], a[7], a[8]);
    m.field_uT = a[9];
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) m.soft_iron(r, c) = b[static_cast<std::size_t>(3 * r + c)];
    return m;
}

namespace {
// "soft iron [1][2] sent 0.01234, echoed 0.012 (tolerance 0.0001)": the numbers, so that a
// board that rounds can be told from one that stored something else.
template <typename Matrix>
void addDifference(std::string& why, const char* what, const Matrix& sent, const Matrix& echo,
                   double tolerance) {
    Eigen::Index r = 0, c = 0;
    if ((sent - echo).cwiseAbs().maxCoeff(&r, &c) <= tolerance) return;
    char text[200];
    const std::string index = sent.cols() > 1
                                  ? "[" + std::to_string(r) + "][" + std::to_string(c) + "]"
                              : sent.rows() > 1 ? "[" + std::to_string(r) + "]"
                                                : "";
    std::snprintf(text, sizeof text, "%s%s sent %.6g, echoed %.6g (tolerance %g); ", what,
                  index.c_str(), sent(r, c), echo(r, c), tolerance);
    why += text;
}
}  // namespace

std::string motionCalEchoMismatch(const MotionCalValues& sent, const MotionCalValues& echo) {
    std::string why;
    addDifference(why, "hard iron", sent.hard_iron_uT, echo.hard_iron_uT, 0.01);
    addDifference(why, "field strength", Eigen::Matrix<double, 1, 1>(sent.field_uT),
                  Eigen::Matrix<double, 1, 1>(echo.field_uT), 0.01);
    addDifference(why, "soft iron", sent.soft_iron, echo.soft_iron, 1e-4);
    if (!why.empty()) why.resize(why.size() - 2);
    return why;
}

}  // namespace imuwb::protocol
