// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Session files: CSV with `# key: value` metadata lines, then a header row naming the columns
// with SI units in the names, then one row per sample (README.md, "File formats").
// Metadata lines between the rows are metadata too: a recording notes there what it learned from
// the stream while it ran (an autopilot's HEARTBEAT: Decoder::readingsCorrectedBy).
//
// Required columns: t_s, acc_{x,y,z}_mps2, gyro_{x,y,z}_radps, mag_{x,y,z}_uT.
// Optional groups (all of a group or none): ref_q{w,x,y,z} (reference attitude, body to NED),
// true_q{w,x,y,z} (true attitude), true_gyro_bias_{x,y,z}_radps, `scored` (0/1), temp_C and
// host_time_s (a recording's host arrival time, >= 0 and never decreasing).
// Ranges (imu_sample.h): acc within +-4000 m/s^2, gyro and the true gyro bias within
// +-400 rad/s, mag within +-10000 uT, the times within +-1e10 s, temp_C -60..150; beyond is
// refused with the place, as is anything not a finite number.
// An attitude group may leave all four fields of a row empty: no attitude for that sample.
// Numbers are written in the shortest form that reads back to the same double, so a
// write/read round trip is bit-exact.

#include <stdexcept>
#include <string>

#include "imuwb/imu_sample.h"

namespace imuwb::io {

// A malformed file: where (file, line, column; 1-based) and what.
class FileFormatError : public std::runtime_error {
  public:
    FileFormatError(std::string file, std::size_t line, std::size_t column, std::string what);
    const std::string& file() const { return file_; }
    std::size_t line() const { return line_; }
    std::size_t column() const { return column_; }
    const std::string& reason() const { return reason_; }

  private:
    std::string file_;
    std::size_t line_;
    std::size_t column_;
    std::string reason_;
};

// A number in an error message: nine significant digits, never the 300 of a 1e300 in fixed
// notation.
std::string messageNumber(double x);

// Parses session text; `name` is used in error messages. Throws FileFormatError and returns
// nothing on any error.
Session parseSessionCsv(std::string_view text, const std::string& name);
std::string formatSessionCsv(const Session& session);

// The same format written a row at a time (a recording): the header for the optional columns
// present, then one line per sample; nullptr leaves a column out (it must match the header).
struct SessionCsvColumns {
    bool reference = false, truth = false, true_gyro_bias = false, scored = false;
    bool temperature = false;  // temp_C [deg C], -60..150, empty where not read
    bool host_time = false;    // host_time_s [s]
};
std::string sessionCsvHeader(const SessionMetadata& metadata, const SessionCsvColumns& columns);
// One "# key: value" line, which a reader takes before the header row or between rows (a
// recording's late metadata). Throws std::invalid_argument for a key that is empty or holds a
// colon or a line break, or a value with a line break.
void appendSessionCsvMetadata(std::string& out, const std::string& key, const std::string& value);
// Throws std::invalid_argument for a sample the reading would refuse: a value not finite or
// beyond any sensor's range (imu_sample.h).
void appendSessionCsvRow(std::string& out, const ImuSample& sample, const Quat* reference,
                         const Quat* truth = nullptr, const Vec3* true_gyro_bias = nullptr,
                         const std::uint8_t* scored = nullptr, bool with_temperature = false,
                         const double* host_time_s = nullptr);

// File versions. Reading loads the whole file or nothing; writing is atomic
// (atomic_file.h). Both throw FileFormatError or std::runtime_error.
Session readSessionCsv(const std::string& path);
void writeSessionCsv(const Session& session, const std::string& path);

}  // namespace imuwb::io
