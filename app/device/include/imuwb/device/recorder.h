// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// A recording, written side by side:
//   NAME.raw  the bytes as they arrived, with host timestamps, so a replay goes through the
//             same decoders: the line "IMUWB-RAW 1", one line of JSON metadata, then records
//             of u64 host time [ns since the recording started], u32 length, the bytes (LE);
//   NAME.csv  the decoded session (session CSV, README), with the reference column.
// Crash-safe: the owner calls flush() after every read it records (and on a timer); a flush
// writes only whole records and whole lines in one write each, so after a kill -9 both files end
// at a boundary and at most the last read is lost. No temporary file + rename: a recording grows
// while it runs. A write that fails (a full disk, a file size limit) stops the recording: what
// that flush had written of a file is cut off again, so both end at a boundary, and nothing more
// is taken (measured before: the CSV ended inside a row, and `record` was aborted by the
// exception thrown through Qt's event loop; test_device_link aFullDiskStopsTheRecordingCleanly).

#include <cstdint>
#include <span>
#include <stdexcept>
#include <string>

#include "imuwb/imu_sample.h"

namespace imuwb::device {

class RecorderError : public std::runtime_error {
  public:
    using std::runtime_error::runtime_error;
};

class Recorder {
  public:
    // Creates NAME.raw and NAME.csv; throws RecorderError naming the file when either exists
    // (a recording is never written over) or cannot be made, leaving neither made.
    Recorder(const std::string& name, const SessionMetadata& metadata);
    ~Recorder();
    Recorder(const Recorder&) = delete;
    Recorder& operator=(const Recorder&) = delete;

    void rawBytes(std::int64_t host_ns, std::span<const std::uint8_t> bytes);
    // `host_time_s`: when its read arrived (StampedSample::host_s), the CSV's host_time_s.
    void sample(const ImuSample& sample, const Quat* reference, double host_time_s);
    // What corrected the readings, as the stream said it (LinkPipeline::readingsCorrectedBy; an
    // autopilot's HEARTBEAT comes after the first samples): written as the CSV's late metadata
    // (flightlog::streamCorrections) when it first comes and again when it changes, so that a
    // fit to the recording is known for a residual. Nothing for an empty `by` or the one written
    // last.
    void noteReadingsCorrectedBy(const std::string& by);
    // Throws RecorderError for the write that failed, once; after it (failure()) a no-op.
    void flush();
    // Closes both files; throws RecorderError when the last flush failed.
    void close();
    // The write that stopped the recording ("NAME.csv: No space left on device"), or empty.
    const std::string& failure() const { return failure_; }
    // Closes and removes both files when nothing at all was recorded (no read, no sample: a
    // port that never connected), so a failed run leaves no header-only pair; true if removed.
    bool discardIfEmpty();

    // Taken so far; after a failure, those in the CSV.
    std::uint64_t samples() const { return samples_; }
    // No read and no sample recorded (what discardIfEmpty removes).
    bool recordedNothing() const { return raw_records_ == 0 && samples_ == 0; }
    const std::string& rawPath() const { return raw_path_; }
    const std::string& csvPath() const { return csv_path_; }

  private:
    // Appends `buffer` to the file whose size is `size`; on a failure cuts the file back to
    // `size`, keeps the reason in failure_ and throws it.
    void writeAll(int fd, std::string& buffer, const std::string& path, std::uint64_t& size);
    // Closes both files, unflushed, and removes them (what was made is not a recording).
    void removeFiles();
    std::string raw_path_, csv_path_;
    int raw_fd_ = -1, csv_fd_ = -1;
    std::string raw_buffer_, csv_buffer_;
    std::uint64_t samples_ = 0;
    std::uint64_t raw_records_ = 0;
    std::uint64_t raw_size_ = 0, csv_size_ = 0;  // bytes written whole
    std::uint64_t samples_written_ = 0, raw_records_written_ = 0;
    std::string failure_;
    std::string corrected_by_;
};

// BASE, or BASE-2, BASE-3, ... whichever names no recording yet (neither .raw nor .csv), for a
// name made from the clock (two recordings started in one second).
std::string unusedRecordingName(const std::string& base);

// Reading NAME.raw back: the metadata and the records. A truncated last record (the recorder
// was killed mid-write of a buffer) is dropped and reported in `truncated_tail_bytes`.
struct RawRecord {
    std::int64_t host_ns = 0;
    std::vector<std::uint8_t> bytes;
};
struct RawRecording {
    std::string metadata_json;
    std::vector<RawRecord> records;
    std::size_t truncated_tail_bytes = 0;
};
// Throws RecorderError for a file that is not a raw recording.
RawRecording readRawRecording(const std::string& path);

}  // namespace imuwb::device
