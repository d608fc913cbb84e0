// SPDX-License-Identifier: GPL-3.0-or-later
#include "motioncal_decoder.h"

#include <cmath>
#include <numbers>
#include <stdexcept>

namespace imuwb::protocol {

MotionCalDecoder::MotionCalDecoder(const std::string& variant) {
    if (variant == "nxp" || variant == "adafruit") {
        adafruit_ = variant == "adafruit";
        named_ = true;
    } else if (!variant.empty()) {
        throw std::invalid_argument("--motioncal-variant '" + variant + "' is not nxp or adafruit");
    }
}

void MotionCalDecoder::feed(std::span<const std::uint8_t> bytes, DecodedBatch& out) {
    lines_.feed(bytes, stats_, [&](const std::string& l) { line(l, out); });
}

void MotionCalDecoder::finish(DecodedBatch& out) {
    if (!adafruit_) decide(false, out);
}

// Held Raw: samples carry the accelerometer in g counts / 8192; the variant sets the gravity.
void MotionCalDecoder::decide(bool adafruit, DecodedBatch& out) {
    adafruit_ = adafruit;
    const double g = adafruit ? kAdafruitGravity_mps2 : kStandardGravity_mps2;
    for (DecodedSample& d : held_) {
        d.sample.acc_mps2 *= g;
        flagImplausible(d.sample);
        out.samples.push_back(d);
    }
    held_.clear();
}

std::string MotionCalDecoder::describe() const {
    // Uni: lines are in m/s^2, rad/s, uT already: no scale to tell.
    if (!seen_raw_) return seen_uni_ ? "Uni: lines only (m/s^2, rad/s, uT: no scale to tell)" : "";
    if (!adafruit_) return {};
    return std::string(*adafruit_ ? "Adafruit's Raw: scale (8192 counts per 9.8 m/s^2)"
                                  : "PJRC/NXP's Raw: scale (8192 counts per 9.80665 m/s^2)") +
           (named_ ? "" : ", recognised from the stream");
}

void MotionCalDecoder::line(const std::string& text, DecodedBatch& out) {
    auto starts = [&](const char* prefix) { return text.rfind(prefix, 0) == 0; };
    const bool raw = starts("Raw:"), uni = starts("Uni:");
    if (starts("Cal1:") || starts("Cal2:")) {
        const bool cal1 = starts("Cal1:");
        if (!parseNumberFields(std::string_view(text).substr(5), fields_) ||
            fields_.size() != (cal1 ? 10u : 9u)) {
            ++stats_.frames_bad_length;
            return;
        }
        ++stats_.frames_accepted;
        out.messages.push_back(text);
        return;
    }
    if (!raw && !uni) {
        if (!adafruit_ && text.find("Adafruit") != std::string::npos) decide(true, out);
        stats_.garbage_bytes += text.size() + 1;
        return;
    }
    // The line after a held Raw: line tells the variant: a Uni: line is Adafruit's.
    if (!adafruit_ && !held_.empty()) decide(uni, out);
    if (!parseNumberFields(std::string_view(text).substr(4), fields_) || fields_.size() != 9) {
        ++stats_.frames_bad_length;
        return;
    }
    if (raw) {
        for (const double f : fields_)
            if (f != std::floor(f) || std::abs(f) > 32768.0) {
                ++stats_.frames_bad_length;  // Raw: holds 16-bit integers
                return;
            }
        seen_raw_ = true;
    } else if (seen_raw_) {
        ++stats_.frames_accepted;  // a valid line, carrying what the Raw: line did
        return;
    } else {
        seen_uni_ = true;
    }
    DecodedSample d;
    d.sample.t_s = NAN;
    const Vec3 a(fields_[0], fields_[1], fields_[2]), g(fields_[3], fields_[4], fields_[5]),
        m(fields_[6], fields_[7], fields_[8]);
    if (raw) {
        // Unknown variant: in units of its gravity until decide() multiplies by it.
        const double gravity = !adafruit_   ? 1.0
                               : *adafruit_ ? kAdafruitGravity_mps2
                                            : kStandardGravity_mps2;
        d.sample.acc_mps2 = a * (gravity / kMotionCalAccCountsPerG);
        d.sample.gyro_radps = g * (std::numbers::pi / 180.0 / kMotionCalGyroCountsPerDps);
        d.sample.mag_uT = m / kMotionCalMagCountsPerUT;
    } else {
        d.sample.acc_mps2 = a;
        d.sample.gyro_radps = g;
        d.sample.mag_uT = m;
    }
    ++stats_.frames_accepted;
    if (!acceptReadings(d.sample)) return;  // Uni: lines are floats; Raw: counts stay in range
    if (raw && !adafruit_) {
        held_.push_back(d);
        return;
    }
    flagImplausible(d.sample);
    out.samples.push_back(d);
}

}  // namespace imuwb::protocol
