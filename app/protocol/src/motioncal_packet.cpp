// SPDX-License-Identifier: GPL-3.0-or-later
#include "imuwb/protocol/motioncal_packet.h"

#include <bit>
#include <cmath>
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

std::string motionCalEchoMismatch(const MotionCalValues& sent, const MotionCalValues& echo) {
    std::string why;
    if ((sent.hard_iron_uT - echo.hard_iron_uT).cwiseAbs().maxCoeff() > 0.01)
        why += "hard iron differs; ";
    if (std::abs(sent.field_uT - echo.field_uT) > 0.01) why += "field strength differs; ";
    if ((sent.soft_iron - echo.soft_iron).cwiseAbs().maxCoeff() > 1e-4)
        why += "soft iron differs; ";
    if (!why.empty()) why.resize(why.size() - 2);
    return why;
}

}  // namespace imuwb::protocol
