// SPDX-License-Identifier: GPL-3.0-or-later
#include "imuwb/io/session_csv.h"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <optional>

#include "imuwb/io/atomic_file.h"

namespace imuwb::io {

std::string messageNumber(double x) {
    char text[32];
    std::snprintf(text, sizeof text, "%.9g", x);
    return text;
}

FileFormatError::FileFormatError(std::string file, std::size_t line, std::size_t column,
                                 std::string what)
    : std::runtime_error(file + ":" + std::to_string(line) + ":" + std::to_string(column) + ": " +
                         what),
      file_(std::move(file)),
      line_(line),
      column_(column),
      reason_(std::move(what)) {}

namespace {

// Column slots; a group's slots are consecutive.
enum Slot : int {
    kT = 0,
    kAcc = 1,      // 3
    kGyro = 4,     // 3
    kMag = 7,      // 3
    kRef = 10,     // 4
    kTrue = 14,    // 4
    kBias = 18,    // 3
    kScored = 21,  // 1
    kTemp = 22,    // 1
    kHost = 23,    // 1
    kSlotCount = 24
};

const std::array<const char*, kSlotCount> kColumnNames = {"t_s",
                                                          "acc_x_mps2",
                                                          "acc_y_mps2",
                                                          "acc_z_mps2",
                                                          "gyro_x_radps",
                                                          "gyro_y_radps",
                                                          "gyro_z_radps",
                                                          "mag_x_uT",
                                                          "mag_y_uT",
                                                          "mag_z_uT",
                                                          "ref_qw",
                                                          "ref_qx",
                                                          "ref_qy",
                                                          "ref_qz",
                                                          "true_qw",
                                                          "true_qx",
                                                          "true_qy",
                                                          "true_qz",
                                                          "true_gyro_bias_x_radps",
                                                          "true_gyro_bias_y_radps",
                                                          "true_gyro_bias_z_radps",
                                                          "scored",
                                                          "temp_C",
                                                          "host_time_s"};

struct Group {
    int first;
    int count;
    bool required;
};
constexpr std::array<Group, 10> kGroups = {{{kT, 1, true},
                                            {kAcc, 3, true},
                                            {kGyro, 3, true},
                                            {kMag, 3, true},
                                            {kRef, 4, false},
                                            {kTrue, 4, false},
                                            {kBias, 3, false},
                                            {kScored, 1, false},
                                            {kTemp, 1, false},
                                            {kHost, 1, false}}};

bool isAttitudeSlot(int slot) { return slot >= kRef && slot < kBias; }
// Fields that may be left empty: an attitude that is missing, a temperature not read.
bool mayBeEmpty(int slot) { return isAttitudeSlot(slot) || slot == kTemp; }

// The range of a numeric column beyond being finite (imu_sample.h); none where the column has
// a check of its own (attitudes, scored, temp_C).
struct ColumnRange {
    double max_abs;
    const char* unit;
};
std::optional<ColumnRange> rangeOf(int slot) {
    if (slot == kT || slot == kHost) return ColumnRange{kMaxAbsTime_s, "s"};
    if (slot >= kAcc && slot < kAcc + 3) return ColumnRange{kMaxAbsAcc_mps2, "m/s^2"};
    if ((slot >= kGyro && slot < kGyro + 3) || (slot >= kBias && slot < kBias + 3))
        return ColumnRange{kMaxAbsGyro_radps, "rad/s"};
    if (slot >= kMag && slot < kMag + 3) return ColumnRange{kMaxAbsMag_uT, "uT"};
    return std::nullopt;
}

std::string_view trim(std::string_view s) {
    while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
    while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
    return s;
}

// Splits on commas; `columns` receives each field's 1-based character column.
void splitFields(std::string_view line, std::vector<std::string_view>& fields,
                 std::vector<std::size_t>& columns) {
    fields.clear();
    columns.clear();
    std::size_t start = 0;
    while (true) {
        const std::size_t comma = line.find(',', start);
        const std::size_t end = comma == std::string_view::npos ? line.size() : comma;
        fields.push_back(line.substr(start, end - start));
        columns.push_back(start + 1);
        if (comma == std::string_view::npos) break;
        start = comma + 1;
    }
}

// Lines ended by LF, CRLF or a lone CR (old Mac editors, some loggers), after a UTF-8 byte
// order mark if there is one (spreadsheets write it).
class LineReader {
  public:
    explicit LineReader(std::string_view text) : text_(text) {
        if (text_.substr(0, 3) == "\xEF\xBB\xBF") text_.remove_prefix(3);
        // CR-only: no LF anywhere, a CR somewhere.
        cr_only_ = text_.find('\n') == std::string_view::npos &&
                   text_.find('\r') != std::string_view::npos;
    }
    bool next(std::string_view& line) {
        if (pos_ >= text_.size()) return false;
        const std::size_t nl = text_.find(cr_only_ ? '\r' : '\n', pos_);
        const std::size_t end = nl == std::string_view::npos ? text_.size() : nl;
        line = text_.substr(pos_, end - pos_);
        if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
        pos_ = end + 1;
        ++number_;
        return true;
    }
    std::size_t number() const { return number_; }

  private:
    std::string_view text_;
    bool cr_only_ = false;
    std::size_t pos_ = 0;
    std::size_t number_ = 0;
};

}  // namespace

Session parseSessionCsv(std::string_view text, const std::string& name) {
    Session session;
    LineReader reader(text);
    std::string_view line;
    auto fail = [&](std::size_t column, const std::string& what) -> FileFormatError {
        return FileFormatError(name, reader.number(), column, what);
    };

    // "# key: value"; `late`: after the header row, where a recording notes what it learned
    // from the stream while it ran (a value given again replaces the earlier one).
    auto readMetadata = [&](std::string_view metadata_line, bool late) {
        const std::string_view body = trim(metadata_line.substr(1));
        const std::size_t colon = body.find(':');
        if (colon == std::string_view::npos || trim(body.substr(0, colon)).empty())
            throw fail(1, "metadata line must read '# key: value'");
        std::string key(trim(body.substr(0, colon))), value(trim(body.substr(colon + 1)));
        if (late)
            session.setMetadata(key, value);
        else
            session.metadata.emplace_back(std::move(key), std::move(value));
    };

    // Metadata, then the header row.
    bool have_header = false;
    while (reader.next(line)) {
        if (trim(line).empty()) continue;
        if (line.front() == '#') {
            readMetadata(line, false);
            continue;
        }
        have_header = true;
        break;
    }
    if (!have_header) {
        throw FileFormatError(
            name, std::max<std::size_t>(reader.number(), 1), 1,
            text.empty() ? "empty file: no header row" : "no header row after the metadata");
    }

    std::vector<std::string_view> fields;
    std::vector<std::size_t> columns;
    splitFields(line, fields, columns);
    std::vector<int> slot_of_field(fields.size(), -1);
    std::array<int, kSlotCount> field_of_slot;
    field_of_slot.fill(-1);
    for (std::size_t f = 0; f < fields.size(); ++f) {
        const std::string_view col = trim(fields[f]);
        int slot = -1;
        for (int s = 0; s < kSlotCount; ++s)
            if (col == kColumnNames[s]) slot = s;
        if (slot < 0) {
            // A new user's walk: another tool's CSV was refused without a word of what a
            // session file holds or how such a file is read.
            std::string required;
            for (int s = kT; s < kRef; ++s)
                required += (s == kT ? "" : ", ") + std::string(kColumnNames[s]);
            throw fail(columns[f], "unknown column '" + std::string(col) +
                                       "': a session file's columns are " + required +
                                       ", then optional groups (README, \"File formats\"); "
                                       "another tool's log is read with `imu-workbench-cli "
                                       "convert FILE --columns auto|MAPPING -o SESSION.csv`");
        }
        if (field_of_slot[slot] >= 0)
            throw fail(columns[f], "column '" + std::string(col) + "' appears twice");
        slot_of_field[f] = slot;
        field_of_slot[slot] = static_cast<int>(f);
    }
    for (const Group& g : kGroups) {
        int present = 0;
        for (int s = g.first; s < g.first + g.count; ++s) present += field_of_slot[s] >= 0;
        for (int s = g.first; s < g.first + g.count; ++s) {
            if (field_of_slot[s] >= 0) continue;
            if (g.required || present > 0)
                throw fail(1, std::string("missing column '") + kColumnNames[s] + "'" +
                                  (g.required ? "" : " (its group is incomplete)"));
        }
    }
    const bool has_ref = field_of_slot[kRef] >= 0, has_true = field_of_slot[kTrue] >= 0;
    const bool has_bias = field_of_slot[kBias] >= 0, has_scored = field_of_slot[kScored] >= 0;
    const bool has_temp = field_of_slot[kTemp] >= 0, has_host = field_of_slot[kHost] >= 0;

    std::array<double, kSlotCount> values{};
    std::array<bool, kSlotCount> empty{};
    const std::size_t header_line = reader.number();
    while (reader.next(line)) {
        if (trim(line).empty()) continue;
        if (line.front() == '#') {
            readMetadata(line, true);
            continue;
        }
        splitFields(line, fields, columns);
        if (fields.size() != slot_of_field.size()) {
            throw fail(fields.size() > slot_of_field.size() ? columns[slot_of_field.size()]
                                                            : line.size() + 1,
                       "expected " + std::to_string(slot_of_field.size()) + " fields, found " +
                           std::to_string(fields.size()));
        }
        for (std::size_t f = 0; f < fields.size(); ++f) {
            const int slot = slot_of_field[f];
            const std::string_view v = trim(fields[f]);
            const std::string col_name = kColumnNames[slot];
            empty[slot] = v.empty();
            if (v.empty()) {
                if (!mayBeEmpty(slot))
                    throw fail(columns[f], "empty field in column '" + col_name + "'");
                continue;
            }
            double x = 0.0;
            const auto [ptr, ec] = std::from_chars(v.data(), v.data() + v.size(), x);
            if (ec != std::errc() || ptr != v.data() + v.size())
                throw fail(columns[f],
                           "column '" + col_name + "': '" + std::string(v) + "' is not a number");
            // The hint only where an empty cell is allowed (an attitude that is missing): an
            // empty sensor cell is refused too.
            if (!std::isfinite(x))
                throw fail(columns[f], "column '" + col_name + "': " + std::string(v) +
                                           " is not allowed" +
                                           (mayBeEmpty(slot) ? " (leave it empty instead)" : ""));
            if (const auto range = rangeOf(slot); range && !(std::abs(x) <= range->max_abs))
                throw fail(columns[f], "column '" + col_name + "': " + messageNumber(x) +
                                           " is outside " + messageNumber(-range->max_abs) + ".." +
                                           messageNumber(range->max_abs) + " " + range->unit +
                                           " (beyond any sensor's range)");
            values[slot] = x;
        }
        const std::size_t column_t = columns[field_of_slot[kT]];
        if (!session.samples.empty() && !(values[kT] > session.samples.back().t_s)) {
            throw fail(column_t, "time does not increase: " + messageNumber(values[kT]) +
                                     " s after " + messageNumber(session.samples.back().t_s) +
                                     " s");
        }
        ImuSample s;
        s.t_s = values[kT];
        s.acc_mps2 = Vec3(values[kAcc], values[kAcc + 1], values[kAcc + 2]);
        s.gyro_radps = Vec3(values[kGyro], values[kGyro + 1], values[kGyro + 2]);
        s.mag_uT = Vec3(values[kMag], values[kMag + 1], values[kMag + 2]);
        if (has_temp && !empty[kTemp]) {
            if (values[kTemp] < kMinTemperature_C || values[kTemp] > kMaxTemperature_C)
                throw fail(columns[field_of_slot[kTemp]],
                           "column 'temp_C': " + messageNumber(values[kTemp]) +
                               " is outside -60..150 deg C");
            s.temp_C = values[kTemp];
        }
        session.samples.push_back(s);

        auto readAttitude = [&](int first, std::vector<Quat>& out) {
            int n_empty = 0;
            for (int s2 = first; s2 < first + 4; ++s2) n_empty += empty[s2];
            if (n_empty == 4) {
                out.push_back(missingAttitude());
                return;
            }
            if (n_empty != 0)
                throw fail(columns[field_of_slot[first]],
                           std::string("attitude '") + kColumnNames[first] +
                               "...' is partly empty: give all four components or none");
            const Quat q(values[first], values[first + 1], values[first + 2], values[first + 3]);
            if (std::abs(q.norm() - 1.0) > 1e-3)
                throw fail(columns[field_of_slot[first]],
                           std::string("attitude '") + kColumnNames[first] +
                               "...' is not a unit quaternion (norm " + std::to_string(q.norm()) +
                               ")");
            out.push_back(q);
        };
        if (has_ref) readAttitude(kRef, session.reference);
        if (has_true) readAttitude(kTrue, session.truth);
        if (has_bias)
            session.true_gyro_bias_radps.emplace_back(values[kBias], values[kBias + 1],
                                                      values[kBias + 2]);
        if (has_host) {
            // Samples of one read share its arrival time; a later read is not earlier.
            const double h = values[kHost];
            if (h < 0.0 || (!session.host_time_s.empty() && h < session.host_time_s.back()))
                throw fail(columns[field_of_slot[kHost]],
                           "column 'host_time_s': " + messageNumber(h) +
                               " s is negative or before the row above");
            session.host_time_s.push_back(h);
        }
        if (has_scored) {
            const double v = values[kScored];
            if (v != 0.0 && v != 1.0)
                throw fail(columns[field_of_slot[kScored]], "column 'scored' must be 0 or 1");
            session.scored.push_back(static_cast<std::uint8_t>(v));
        }
    }
    if (session.samples.empty())
        throw FileFormatError(name, header_line, 1, "no data rows after the header");
    return session;
}

namespace {

void appendNumber(std::string& out, double v) {
    char buf[32];
    const auto [ptr, ec] = std::to_chars(buf, buf + sizeof buf, v);
    out.append(buf, ptr);
}

void appendAttitude(std::string& out, const Quat& q) {
    if (isMissing(q)) {
        out += ",,,,";
        return;
    }
    for (double c : {q.w(), q.x(), q.y(), q.z()}) {
        out += ',';
        appendNumber(out, c);
    }
}

void checkLength(std::size_t have, std::size_t want, const char* what) {
    if (have != 0 && have != want)
        throw std::invalid_argument(std::string("session has ") + std::to_string(have) + " " +
                                    what + " entries for " + std::to_string(want) + " samples");
}

}  // namespace

void appendSessionCsvMetadata(std::string& out, const std::string& key, const std::string& value) {
    if (key.empty() || key.find_first_of(":\n\r") != std::string::npos ||
        value.find_first_of("\n\r") != std::string::npos)
        throw std::invalid_argument("metadata '" + key + "' cannot be written on one line");
    out += "# " + key + ": " + value + "\n";
}

std::string sessionCsvHeader(const SessionMetadata& metadata, const SessionCsvColumns& c) {
    std::string out;
    for (const auto& [k, v] : metadata) appendSessionCsvMetadata(out, k, v);
    bool first = true;
    auto header = [&](int from, int count) {
        for (int i = from; i < from + count; ++i) {
            if (!first) out += ',';
            first = false;
            out += kColumnNames[i];
        }
    };
    header(kT, 10);
    if (c.reference) header(kRef, 4);
    if (c.truth) header(kTrue, 4);
    if (c.true_gyro_bias) header(kBias, 3);
    if (c.scored) header(kScored, 1);
    if (c.temperature) header(kTemp, 1);
    if (c.host_time) header(kHost, 1);
    out += '\n';
    return out;
}

void appendSessionCsvRow(std::string& out, const ImuSample& smp, const Quat* reference,
                         const Quat* truth, const Vec3* true_gyro_bias, const std::uint8_t* scored,
                         bool with_temperature, const double* host_time_s) {
    // What the reading refuses is not written either: a file written is one that can be read.
    if (!(std::abs(smp.t_s) <= kMaxAbsTime_s) || !readingsWithinSensorRanges(smp))
        throw std::invalid_argument(
            "the sample at t = " + messageNumber(smp.t_s) +
            " s has a value that is not finite or is beyond any sensor's range (" +
            messageNumber(kMaxAbsAcc_mps2) + " m/s^2, " + messageNumber(kMaxAbsGyro_radps) +
            " rad/s, " + messageNumber(kMaxAbsMag_uT) + " uT, " + messageNumber(kMaxAbsTime_s) +
            " s); it cannot be written");
    appendNumber(out, smp.t_s);
    for (const Vec3* v : {&smp.acc_mps2, &smp.gyro_radps, &smp.mag_uT})
        for (int k = 0; k < 3; ++k) {
            out += ',';
            appendNumber(out, (*v)(k));
        }
    if (reference) appendAttitude(out, *reference);
    if (truth) appendAttitude(out, *truth);
    if (true_gyro_bias)
        for (int k = 0; k < 3; ++k) {
            out += ',';
            appendNumber(out, (*true_gyro_bias)(k));
        }
    if (scored) out += *scored ? ",1" : ",0";
    if (with_temperature) {
        out += ',';
        if (smp.hasTemperature()) appendNumber(out, smp.temp_C);
    }
    if (host_time_s) {
        out += ',';
        appendNumber(out, *host_time_s);
    }
    out += '\n';
}

std::string formatSessionCsv(const Session& s) {
    const std::size_t n = s.samples.size();
    checkLength(s.reference.size(), n, "reference");
    checkLength(s.truth.size(), n, "truth");
    checkLength(s.true_gyro_bias_radps.size(), n, "true gyro bias");
    checkLength(s.scored.size(), n, "scored");
    checkLength(s.host_time_s.size(), n, "host time");
    const bool temperature = std::any_of(s.samples.begin(), s.samples.end(),
                                         [](const ImuSample& x) { return x.hasTemperature(); });
    const SessionCsvColumns columns{
        !s.reference.empty(), !s.truth.empty(), !s.true_gyro_bias_radps.empty(),
        !s.scored.empty(),    temperature,      !s.host_time_s.empty()};
    std::string out = sessionCsvHeader(s.metadata, columns);
    out.reserve(out.size() + n * 200);
    for (std::size_t i = 0; i < n; ++i) {
        try {
            appendSessionCsvRow(out, s.samples[i], columns.reference ? &s.reference[i] : nullptr,
                                columns.truth ? &s.truth[i] : nullptr,
                                columns.true_gyro_bias ? &s.true_gyro_bias_radps[i] : nullptr,
                                columns.scored ? &s.scored[i] : nullptr, columns.temperature,
                                columns.host_time ? &s.host_time_s[i] : nullptr);
        } catch (const std::invalid_argument& e) {
            throw std::invalid_argument("sample " + std::to_string(i) + ": " + e.what());
        }
    }
    return out;
}

Session readSessionCsv(const std::string& path) {
    return parseSessionCsv(readWholeFile(path), path);
}

void writeSessionCsv(const Session& session, const std::string& path) {
    writeFileAtomically(path, formatSessionCsv(session));
}

}  // namespace imuwb::io
