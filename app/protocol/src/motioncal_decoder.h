// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// MotionCal's text protocol (PJRC; ../shared/notes/serial-formats.md): `Raw:` lines of nine
// integers (accelerometer 8192 counts per g, gyro 16 counts per deg/s, magnetometer 10 counts
// per uT), Adafruit's `Uni:` lines of nine floats (m/s^2, rad/s, uT; used only while no `Raw:`
// line has been seen, since some sketches print both), and the `Cal1:`/`Cal2:` echo lines,
// passed on as messages.
// The accelerometer's counts: PJRC's NXP sketch prints 8192 per standard gravity (9.80665
// m/s^2); Adafruit's sketches print int(a * 8192 / 9.8), 0.068 % more. The variant is the one
// named, or else Adafruit's when the stream shows it (its banner "Adafruit ...", or a `Uni:`
// line after a `Raw:` line, which only Adafruit's sketches print), NXP's otherwise; until the
// line after the first `Raw:` line tells, that sample is held.

#include "imuwb/protocol/decoder.h"
#include "line_splitter.h"

namespace imuwb::protocol {

class MotionCalDecoder final : public Decoder {
  public:
    // `variant` "", "nxp" or "adafruit"; throws std::invalid_argument otherwise.
    explicit MotionCalDecoder(const std::string& variant = {});
    std::string name() const override { return "motioncal"; }
    void feed(std::span<const std::uint8_t> bytes, DecodedBatch& out) override;
    void finish(DecodedBatch& out) override;
    std::size_t pending() const override { return held_.size(); }
    std::string describe() const override;

  private:
    void line(const std::string& text, DecodedBatch& out);
    void decide(bool adafruit, DecodedBatch& out);
    LineSplitter lines_;
    std::vector<double> fields_;
    bool seen_raw_ = false;
    bool seen_uni_ = false;         // a Uni: line taken as the sample (no Raw: line before it)
    std::optional<bool> adafruit_;  // the variant, once known
    bool named_ = false;
    std::vector<DecodedSample> held_;  // Raw: samples in counts' g units until the variant is known
};

// MotionCal's units.
inline constexpr double kMotionCalAccCountsPerG = 8192.0;
inline constexpr double kAdafruitGravity_mps2 = 9.8;  // Adafruit's sketches divide by it
inline constexpr double kMotionCalGyroCountsPerDps = 16.0;
inline constexpr double kMotionCalMagCountsPerUT = 10.0;

}  // namespace imuwb::protocol
