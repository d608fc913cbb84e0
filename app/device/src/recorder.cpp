// SPDX-License-Identifier: GPL-3.0-or-later
#include "imuwb/device/recorder.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <optional>

#include "imuwb/flightlog/flight_log_session.h"
#include "imuwb/io/atomic_file.h"
#include "imuwb/io/session_csv.h"

namespace imuwb::device {

namespace {

constexpr const char* kExistsReason =
    ": exists; a recording is never written over (give another name, or move the earlier "
    "recording away)";

// O_EXCL: a recording is never written over (an earlier one of the same name was replaced by
// a failed run's header).
int createFile(const std::string& path) {
    const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
    if (fd < 0 && errno == EEXIST) throw RecorderError(path + kExistsReason);
    if (fd < 0 && errno == ENOENT) {
        const std::string folder = std::filesystem::path(path).parent_path().string();
        throw RecorderError(path + ": cannot create a file in " + (folder.empty() ? "." : folder) +
                            ": no such folder");
    }
    if (fd < 0) throw RecorderError(path + ": cannot create: " + std::strerror(errno));
    return fd;
}

bool recordingFileExists(const std::string& path) {
    struct stat st {};
    return ::lstat(path.c_str(), &st) == 0;
}

std::string jsonEscaped(const std::string& s) {
    std::string out;
    for (const char c : s) {
        if (c == '"' || c == '\\') out += '\\';
        if (static_cast<unsigned char>(c) < 0x20) continue;
        out += c;
    }
    return out;
}

}  // namespace

Recorder::Recorder(const std::string& name, const SessionMetadata& metadata)
    : raw_path_(name + ".raw"), csv_path_(name + ".csv") {
    // Both checked before either is made: one of the pair alone is a recording too.
    for (const std::string* path : {&raw_path_, &csv_path_})
        if (recordingFileExists(*path)) throw RecorderError(*path + kExistsReason);
    raw_fd_ = createFile(raw_path_);
    try {
        csv_fd_ = createFile(csv_path_);
    } catch (const RecorderError&) {
        removeFiles();
        throw;
    }
    std::string json = "{";
    for (std::size_t i = 0; i < metadata.size(); ++i)
        json += (i ? ", \"" : "\"") + jsonEscaped(metadata[i].first) + "\": \"" +
                jsonEscaped(metadata[i].second) + "\"";
    raw_buffer_ = "IMUWB-RAW 1\n" + json + "}\n";
    io::SessionCsvColumns columns;
    columns.reference = true;
    columns.temperature = true;  // empty fields where the board sends none
    columns.host_time = true;
    csv_buffer_ = io::sessionCsvHeader(metadata, columns);
    try {
        flush();
    } catch (const RecorderError&) {
        removeFiles();  // nothing half-written: the headers did not go down (a full disk)
        throw;
    }
}

Recorder::~Recorder() {
    try {
        close();
    } catch (const RecorderError&) {
        // A destructor cannot report; close() is the place to see the error.
    }
}

void Recorder::rawBytes(std::int64_t host_ns, std::span<const std::uint8_t> bytes) {
    if (!failure_.empty()) return;
    char head[12];
    const auto t = static_cast<std::uint64_t>(host_ns);
    const auto n = static_cast<std::uint32_t>(bytes.size());
    for (int i = 0; i < 8; ++i) head[i] = static_cast<char>(t >> (8 * i));
    for (int i = 0; i < 4; ++i) head[8 + i] = static_cast<char>(n >> (8 * i));
    raw_buffer_.append(head, sizeof head);
    raw_buffer_.append(reinterpret_cast<const char*>(bytes.data()), bytes.size());
    ++raw_records_;
}

void Recorder::sample(const ImuSample& s, const Quat* reference, double host_time_s) {
    if (!failure_.empty()) return;
    const Quat missing = missingAttitude();
    io::appendSessionCsvRow(csv_buffer_, s, reference ? reference : &missing, nullptr, nullptr,
                            nullptr, true, &host_time_s);
    ++samples_;
}

void Recorder::noteReadingsCorrectedBy(const std::string& by) {
    if (by.empty() || by == corrected_by_ || !failure_.empty()) return;
    corrected_by_ = by;
    for (const auto& [key, value] : flightlog::streamCorrections(by))
        io::appendSessionCsvMetadata(csv_buffer_, key, value);
}

void Recorder::writeAll(int fd, std::string& buffer, const std::string& path, std::uint64_t& size) {
    std::size_t off = 0;
    while (off < buffer.size()) {
        const ssize_t n = ::write(fd, buffer.data() + off, buffer.size() - off);
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) {
            // A write that returns 0 sets no errno: a disk that took nothing is a full one.
            const int error = n < 0 ? errno : ENOSPC;
            failure_ = path + ": " + std::strerror(error);
            // What this flush wrote ends inside a record or a line: cut it off again.
            if (off > 0 && (::ftruncate(fd, static_cast<off_t>(size)) != 0 ||
                            ::lseek(fd, static_cast<off_t>(size), SEEK_SET) < 0))
                failure_ += " (and it could not be cut back to its last whole line)";
            buffer.clear();
            throw RecorderError(failure_);
        }
        off += static_cast<std::size_t>(n);
    }
    size += buffer.size();
    buffer.clear();
}

void Recorder::flush() {
    if (!failure_.empty()) return;
    const std::uint64_t raw_before = raw_size_, raw_records_before = raw_records_written_;
    try {
        if (raw_fd_ >= 0) writeAll(raw_fd_, raw_buffer_, raw_path_, raw_size_);
        raw_records_written_ = raw_records_;
        if (csv_fd_ >= 0) writeAll(csv_fd_, csv_buffer_, csv_path_, csv_size_);
    } catch (const RecorderError&) {
        csv_buffer_.clear();
        samples_ = samples_written_;
        raw_records_ = raw_records_written_;
        // The raw file holds no read the CSV has not: the reads of a flush whose rows did not
        // go down are cut off it again.
        if (raw_fd_ >= 0 && raw_size_ != raw_before &&
            ::ftruncate(raw_fd_, static_cast<off_t>(raw_before)) == 0 &&
            ::lseek(raw_fd_, static_cast<off_t>(raw_before), SEEK_SET) >= 0) {
            raw_size_ = raw_before;
            raw_records_ = raw_records_written_ = raw_records_before;
        }
        throw;
    }
    samples_written_ = samples_;
}

void Recorder::close() {
    if (raw_fd_ < 0) return;
    std::optional<RecorderError> failed;
    try {
        flush();
    } catch (const RecorderError& e) {
        failed = e;  // the files are closed all the same
    }
    ::fsync(raw_fd_);
    ::fsync(csv_fd_);
    ::close(raw_fd_);
    ::close(csv_fd_);
    raw_fd_ = csv_fd_ = -1;
    if (failed) throw *failed;
}

void Recorder::removeFiles() {
    for (int* fd : {&raw_fd_, &csv_fd_}) {
        if (*fd >= 0) ::close(*fd);
        *fd = -1;
    }
    ::unlink(raw_path_.c_str());
    ::unlink(csv_path_.c_str());
}

bool Recorder::discardIfEmpty() {
    if (!recordedNothing()) return false;
    removeFiles();
    return true;
}

std::string unusedRecordingName(const std::string& base) {
    auto taken = [](const std::string& name) {
        return recordingFileExists(name + ".raw") || recordingFileExists(name + ".csv");
    };
    if (!taken(base)) return base;
    for (int i = 2;; ++i)
        if (const std::string name = base + "-" + std::to_string(i); !taken(name)) return name;
}

RawRecording readRawRecording(const std::string& path) {
    const std::string text = io::readWholeFile(path);
    RawRecording r;
    const std::string magic = "IMUWB-RAW 1\n";
    if (text.compare(0, magic.size(), magic) != 0)
        throw RecorderError(path + ": not a raw recording (no \"IMUWB-RAW 1\" first line)");
    const auto end = text.find('\n', magic.size());
    if (end == std::string::npos) throw RecorderError(path + ": the metadata line is cut off");
    r.metadata_json = text.substr(magic.size(), end - magic.size());
    std::size_t at = end + 1;
    auto byte = [&](std::size_t i) { return static_cast<std::uint8_t>(text[i]); };
    while (at < text.size()) {
        if (text.size() - at < 12) break;
        std::uint64_t t = 0;
        std::uint32_t n = 0;
        for (int i = 0; i < 8; ++i) t |= static_cast<std::uint64_t>(byte(at + i)) << (8 * i);
        for (int i = 0; i < 4; ++i) n |= static_cast<std::uint32_t>(byte(at + 8 + i)) << (8 * i);
        if (text.size() - at - 12 < n) break;
        RawRecord rec;
        rec.host_ns = static_cast<std::int64_t>(t);
        rec.bytes.assign(text.begin() + static_cast<std::ptrdiff_t>(at + 12),
                         text.begin() + static_cast<std::ptrdiff_t>(at + 12 + n));
        r.records.push_back(std::move(rec));
        at += 12 + n;
    }
    r.truncated_tail_bytes = text.size() - at;
    return r;
}

}  // namespace imuwb::device
