// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Generic ASCII lines: numbers separated by commas, tabs or spaces, one sample per line.
// Which column is what comes from, in order of precedence:
//  1. a column mapping (the decoder's option string), e.g.
//       "t=0@ms;acc=1,2,3@g;gyro=4,5,6@deg/s;mag=7,8,9@uT;temp=10@C"
//     units: t s|ms|us; acc m/s2|g|mg; gyro rad/s|deg/s|mrad/s; mag uT|nT|gauss|mgauss;
//     temp C|K (optional);
//  2. a header line of names: t, t_s, time, time_ms, timestamp_us, ...; ax, acc_x, accel_x,
//     acc_x_mps2, acc_x_g, ...; gx, gyro_x, gyr_x_dps, ...; mx, mag_x, mag_x_gauss, ...;
//     temp, temperature, temp_c (optional, deg C);
//     (a unit suffix after the axis; none means the session model's unit);
//  3. nothing: 9 numbers are acc, gyro, mag in m/s^2, rad/s, uT; 10 numbers a time first. The
//     count is the one kLayoutLines consecutive lines agree on (a stream joined mid-line starts
//     with a piece of one: "9 numbers" after a cut time field fixed the layout and every real
//     line was rejected); the lines before it are rejected frames.
// A time column whose unit nobody stated (no mapping unit, a header "t" or "time", or no header)
// is in the first of s, ms, us in which the median of its first steps is a rate of 5 Hz .. 5 kHz
// (a logger's milliseconds were read as seconds: 10 s became 9990 s); describe() says which.
// A line of the wrong field count or with a non-number is a rejected frame. With a time column,
// samples the steps show missing count as lost (Decoder::countByClock).

#include <array>
#include <optional>

#include "imuwb/protocol/decoder.h"
#include "line_splitter.h"

namespace imuwb::protocol {

struct AsciiColumns {
    std::optional<int> t;
    double t_scale = 1.0;                                  // to s
    std::array<int, 9> sensor{0, 1, 2, 3, 4, 5, 6, 7, 8};  // acc xyz, gyro xyz, mag xyz
    std::array<double, 3> scale{1.0, 1.0, 1.0};            // to m/s^2, rad/s, uT
    std::size_t fields = 9;
    bool t_unit_stated = false;
    std::optional<int> temperature;   // deg C after temperature_offset
    double temperature_offset = 0.0;  // -273.15 for kelvin
};

// Throws std::invalid_argument naming the part of the mapping that is wrong.
AsciiColumns parseColumnMapping(const std::string& mapping);
// nullopt when the line is not a header this decoder understands.
std::optional<AsciiColumns> parseHeaderLine(const std::string& line);

class AsciiDecoder final : public Decoder {
  public:
    explicit AsciiDecoder(const std::string& mapping, std::size_t max_line = 512);
    std::string name() const override { return "ascii"; }
    void feed(std::span<const std::uint8_t> bytes, DecodedBatch& out) override;
    void finish(DecodedBatch& out) override;
    std::size_t pending() const override { return unscaled_.size() + undecided_.size(); }
    std::string describe() const override;

  private:
    static constexpr std::size_t kUnitSamples = 9;  // 8 steps
    static constexpr std::size_t kLayoutLines = 3;
    void line(const std::string& text, DecodedBatch& out);
    // Without a header or mapping: holds numeric lines until their field count is agreed on.
    void inferLayout(DecodedBatch& out);
    void decodeFields(const std::vector<double>& fields, DecodedBatch& out);
    void inferTimeUnit(DecodedBatch& out);
    std::vector<DecodedSample> unscaled_;
    std::optional<double> time_scale_;
    std::string time_unit_;
    LineSplitter lines_;
    std::vector<double> fields_;
    std::vector<std::vector<double>> undecided_;  // lines of one count, no layout yet
    std::optional<AsciiColumns> columns_;
    bool fixed_ = false;  // from a mapping: headers are not looked for
};

}  // namespace imuwb::protocol
