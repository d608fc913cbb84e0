// SPDX-License-Identifier: GPL-3.0-or-later
#include "ascii_decoder.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <numbers>
#include <sstream>
#include <stdexcept>

namespace imuwb::protocol {

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

// The factor from `unit` to the session model's unit of sensor 0 (acc), 1 (gyro), 2 (mag) or
// 3 (time); nullopt when unknown.
std::optional<double> unitScale(int sensor, const std::string& unit) {
    struct U {
        int sensor;
        const char* name;
        double scale;
    };
    static const U units[] = {{0, "m/s2", 1.0},
                              {0, "mps2", 1.0},
                              {0, "g", kStandardGravity_mps2},
                              {0, "mg", kStandardGravity_mps2 / 1000.0},
                              {1, "rad/s", 1.0},
                              {1, "radps", 1.0},
                              {1, "rads", 1.0},
                              {1, "deg/s", kDeg},
                              {1, "dps", kDeg},
                              {1, "degps", kDeg},
                              {1, "mrad/s", 1e-3},
                              {1, "mradps", 1e-3},
                              {2, "ut", 1.0},
                              {2, "nt", 1e-3},
                              {2, "gauss", 100.0},
                              {2, "ga", 100.0},
                              {2, "mgauss", 0.1},
                              {2, "mga", 0.1},
                              {3, "s", 1.0},
                              {3, "ms", 1e-3},
                              {3, "us", 1e-6}};
    std::string u = unit;
    std::transform(u.begin(), u.end(), u.begin(), [](unsigned char c) { return std::tolower(c); });
    for (const U& x : units)
        if (x.sensor == sensor && u == x.name) return x.scale;
    return std::nullopt;
}

int sensorIndex(const std::string& name) {
    if (name == "acc" || name == "accel" || name == "a") return 0;
    if (name == "gyro" || name == "gyr" || name == "g") return 1;
    if (name == "mag" || name == "m") return 2;
    return -1;
}

}  // namespace

AsciiColumns parseColumnMapping(const std::string& mapping) {
    AsciiColumns c;
    std::array<bool, 3> seen{};
    int max_column = -1;
    std::stringstream groups(mapping);
    std::string group;
    while (std::getline(groups, group, ';')) {
        const auto eq = group.find('=');
        if (eq == std::string::npos)
            throw std::invalid_argument("column mapping '" + group +
                                        "': expected NAME=COLUMNS@UNIT");
        const std::string name = group.substr(0, eq);
        std::string rest = group.substr(eq + 1), unit;
        if (const auto at = rest.find('@'); at != std::string::npos) {
            unit = rest.substr(at + 1);
            rest = rest.substr(0, at);
        }
        std::vector<int> cols;
        std::stringstream cs(rest);
        std::string col;
        while (std::getline(cs, col, ',')) {
            try {
                std::size_t used = 0;
                const int v = std::stoi(col, &used);
                if (used != col.size() || v < 0 || v > 63) throw std::invalid_argument(col);
                cols.push_back(v);
            } catch (const std::exception&) {
                throw std::invalid_argument("column mapping '" + group + "': '" + col +
                                            "' is not a column number 0..63");
            }
            max_column = std::max(max_column, cols.back());
        }
        if (name == "temp") {
            if (cols.size() != 1)
                throw std::invalid_argument("column mapping '" + group +
                                            "': temp takes one column");
            if (!unit.empty() && unit != "C" && unit != "K")
                throw std::invalid_argument("column mapping '" + group + "': unknown unit '" +
                                            unit + "' (C or K)");
            c.temperature = cols[0];
            c.temperature_offset = unit == "K" ? -273.15 : 0.0;
            continue;
        }
        const int sensor = name == "t" ? 3 : sensorIndex(name);
        if (sensor < 0)
            throw std::invalid_argument("column mapping '" + group +
                                        "': the name must be t, acc, gyro or mag");
        if (cols.size() != (sensor == 3 ? 1u : 3u))
            throw std::invalid_argument(
                "column mapping '" + group +
                "': " + (sensor == 3 ? "t takes one column" : "takes three columns"));
        double scale = 1.0;
        if (!unit.empty()) {
            const auto s = unitScale(sensor, unit);
            if (!s)
                throw std::invalid_argument("column mapping '" + group + "': unknown unit '" +
                                            unit + "'");
            scale = *s;
        }
        if (sensor == 3) {
            c.t = cols[0];
            c.t_scale = scale;
            c.t_unit_stated = !unit.empty();
        } else {
            for (int i = 0; i < 3; ++i)
                c.sensor[static_cast<std::size_t>(3 * sensor + i)] = cols[i];
            c.scale[static_cast<std::size_t>(sensor)] = scale;
            seen[static_cast<std::size_t>(sensor)] = true;
        }
    }
    if (!seen[0] || !seen[1] || !seen[2])
        throw std::invalid_argument("column mapping '" + mapping + "': needs acc, gyro and mag");
    c.fields = static_cast<std::size_t>(max_column + 1);
    return c;
}

std::optional<AsciiColumns> parseHeaderLine(const std::string& line) {
    std::vector<std::string> names;
    std::string token;
    for (std::size_t i = 0; i <= line.size(); ++i) {
        const char ch = i < line.size() ? line[i] : ',';
        if (ch == ',' || ch == '\t' || ch == ' ') {
            if (!token.empty()) names.push_back(token);
            token.clear();
        } else {
            token.push_back(static_cast<char>(std::tolower(static_cast<unsigned char>(ch))));
        }
    }
    AsciiColumns c;
    std::array<int, 9> found;
    found.fill(-1);
    for (std::size_t col = 0; col < names.size(); ++col) {
        const std::string& n = names[col];
        const int ci = static_cast<int>(col);
        // Time: t, t_s, time, time_ms, timestamp_us ...
        for (const char* base : {"timestamp", "time", "t"}) {
            const std::string b = base;
            if (n.rfind(b, 0) != 0) continue;
            const std::string rest = n.substr(b.size());
            if (rest.empty()) {
                c.t = ci;
            } else if (rest[0] == '_') {
                if (const auto s = unitScale(3, rest.substr(1))) {
                    c.t = ci;
                    c.t_scale = *s;
                    c.t_unit_stated = true;
                }
            }
            break;
        }
        if (n == "temp" || n == "temperature" || n == "temp_c" || n == "temperature_c") {
            c.temperature = ci;
            continue;
        }
        // Sensors: ax | acc_x | accx | acc_x_unit.
        std::string sensor, unit;
        char axis = 0;
        if (n.size() == 2 && std::string("agm").find(n[0]) != std::string::npos &&
            std::string("xyz").find(n[1]) != std::string::npos) {
            sensor = n.substr(0, 1);
            axis = n[1];
        } else {
            const auto us = n.find('_');
            std::string head = us == std::string::npos ? n : n.substr(0, us);
            std::string tail = us == std::string::npos ? "" : n.substr(us + 1);
            if (!head.empty() && std::string("xyz").find(head.back()) != std::string::npos &&
                sensorIndex(head.substr(0, head.size() - 1)) >= 0) {
                axis = head.back();
                sensor = head.substr(0, head.size() - 1);
                unit = tail;
            } else if (!tail.empty() && std::string("xyz").find(tail[0]) != std::string::npos &&
                       (tail.size() == 1 || tail[1] == '_')) {
                sensor = head;
                axis = tail[0];
                unit = tail.size() > 2 ? tail.substr(2) : "";
            }
        }
        const int s = sensor.empty() ? -1 : sensorIndex(sensor);
        if (s < 0 || !axis) continue;
        if (!unit.empty()) {
            const auto scale = unitScale(s, unit);
            if (!scale) continue;
            c.scale[static_cast<std::size_t>(s)] = *scale;
        }
        found[static_cast<std::size_t>(3 * s + (axis - 'x'))] = ci;
    }
    if (std::find(found.begin(), found.end(), -1) != found.end()) return std::nullopt;
    c.sensor = found;
    c.fields = names.size();
    return c;
}

AsciiDecoder::AsciiDecoder(const std::string& mapping, std::size_t max_line) : lines_(max_line) {
    if (!mapping.empty()) {
        columns_ = parseColumnMapping(mapping);
        fixed_ = true;
    }
}

void AsciiDecoder::feed(std::span<const std::uint8_t> bytes, DecodedBatch& out) {
    lines_.feed(bytes, stats_, [&](const std::string& l) { line(l, out); });
}

void AsciiDecoder::line(const std::string& text, DecodedBatch& out) {
    if (!parseNumberFields(text, fields_)) {
        if (!fixed_) {
            if (auto header = parseHeaderLine(text)) {
                columns_ = header;
                stats_.frames_bad_length += undecided_.size();  // lines of no stated layout
                undecided_.clear();
                return;
            }
        }
        if (!text.empty() && text[0] == '#') return;  // a comment
        ++stats_.frames_bad_length;
        return;
    }
    if (!columns_) {
        if (fields_.size() != 9 && fields_.size() != 10) {
            ++stats_.frames_bad_length;
            return;
        }
        if (!undecided_.empty() && undecided_.front().size() != fields_.size()) {
            stats_.frames_bad_length += undecided_.size();  // a piece of a line, or a banner
            undecided_.clear();
        }
        undecided_.push_back(fields_);
        if (undecided_.size() >= kLayoutLines) inferLayout(out);
        return;
    }
    decodeFields(fields_, out);
}

void AsciiDecoder::inferLayout(DecodedBatch& out) {
    if (undecided_.empty()) return;
    AsciiColumns c;
    c.fields = undecided_.front().size();
    if (c.fields == 10) {
        c.t = 0;
        for (int i = 0; i < 9; ++i) c.sensor[static_cast<std::size_t>(i)] = i + 1;
    }
    columns_ = c;
    for (const std::vector<double>& fields : undecided_) decodeFields(fields, out);
    undecided_.clear();
}

void AsciiDecoder::decodeFields(const std::vector<double>& fields, DecodedBatch& out) {
    const AsciiColumns& c = *columns_;
    if (fixed_ ? fields.size() < c.fields : fields.size() != c.fields) {
        ++stats_.frames_bad_length;
        return;
    }
    DecodedSample d;
    d.sample.t_s = c.t ? fields[static_cast<std::size_t>(*c.t)] * c.t_scale : NAN;
    auto at = [&](int k) {
        return fields[static_cast<std::size_t>(c.sensor[static_cast<std::size_t>(k)])];
    };
    d.sample.acc_mps2 = Vec3(at(0), at(1), at(2)) * c.scale[0];
    d.sample.gyro_radps = Vec3(at(3), at(4), at(5)) * c.scale[1];
    d.sample.mag_uT = Vec3(at(6), at(7), at(8)) * c.scale[2];
    if (c.temperature) {
        const double t_C = fields[static_cast<std::size_t>(*c.temperature)] + c.temperature_offset;
        if (t_C >= kMinTemperature_C && t_C <= kMaxTemperature_C) d.sample.temp_C = t_C;
    }
    ++stats_.frames_accepted;
    if (!acceptReadings(d.sample)) return;
    if (c.t && !c.t_unit_stated && !time_scale_) {
        unscaled_.push_back(d);  // the unit is told by the steps (header)
        if (unscaled_.size() >= kUnitSamples) inferTimeUnit(out);
        return;
    }
    if (c.t && !c.t_unit_stated) d.sample.t_s *= *time_scale_;
    if (c.t) countByClock(d.sample.t_s);  // no sequence numbers: lost by the board's clock
    flagImplausible(d.sample);
    out.samples.push_back(d);
}

void AsciiDecoder::finish(DecodedBatch& out) {
    inferLayout(out);  // a stream shorter than kLayoutLines lines
    if (!unscaled_.empty()) inferTimeUnit(out);
}

void AsciiDecoder::inferTimeUnit(DecodedBatch& out) {
    std::vector<double> steps;
    for (std::size_t i = 1; i < unscaled_.size(); ++i)
        steps.push_back(unscaled_[i].sample.t_s - unscaled_[i - 1].sample.t_s);
    double step = 0.0;
    if (!steps.empty()) {
        std::nth_element(steps.begin(), steps.begin() + steps.size() / 2, steps.end());
        step = steps[steps.size() / 2];
    }
    // The first unit in which the step is a rate a board streams at (5 Hz .. 5 kHz).
    struct Unit {
        const char* name;
        double to_s;
    };
    static const Unit kUnits[] = {{"s", 1.0}, {"ms", 1e-3}, {"us", 1e-6}};
    time_scale_ = 1.0;
    time_unit_ = "s (one step, assumed)";
    for (const Unit& u : kUnits) {
        const double rate_hz = 1.0 / (step * u.to_s);
        if (step > 0.0 && rate_hz >= 5.0 && rate_hz <= 5000.0) {
            time_scale_ = u.to_s;
            time_unit_ = std::string(u.name) + " (inferred from its steps)";
            break;
        }
    }
    for (DecodedSample& d : unscaled_) {
        d.sample.t_s *= *time_scale_;
        countByClock(d.sample.t_s);
        flagImplausible(d.sample);
        out.samples.push_back(d);
    }
    unscaled_.clear();
}

std::string AsciiDecoder::describe() const {
    return time_unit_.empty() ? std::string() : "time column in " + time_unit_;
}

}  // namespace imuwb::protocol
