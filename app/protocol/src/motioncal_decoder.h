// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// MotionCal's text protocol (PJRC; ../shared/notes/serial-formats.md): `Raw:` lines of nine
// integers (accelerometer 8192 counts per g, gyro 16 counts per deg/s, magnetometer 10 counts
// per uT), Adafruit's `Uni:` lines of nine floats (m/s^2, rad/s, uT; used only while no `Raw:`
// line has been seen, since some sketches print both), and the `Cal1:`/`Cal2:` echo lines,
// passed on as messages.

#include "imuwb/protocol/decoder.h"
#include "line_splitter.h"

namespace imuwb::protocol {

class MotionCalDecoder final : public Decoder {
  public:
    std::string name() const override { return "motioncal"; }
    void feed(std::span<const std::uint8_t> bytes, DecodedBatch& out) override;

  private:
    void line(const std::string& text, DecodedBatch& out);
    LineSplitter lines_;
    std::vector<double> fields_;
    bool seen_raw_ = false;
};

// MotionCal's units.
inline constexpr double kMotionCalAccCountsPerG = 8192.0;
inline constexpr double kMotionCalGyroCountsPerDps = 16.0;
inline constexpr double kMotionCalMagCountsPerUT = 10.0;

}  // namespace imuwb::protocol
