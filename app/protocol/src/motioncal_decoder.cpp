// SPDX-License-Identifier: GPL-3.0-or-later
#include "motioncal_decoder.h"

#include <cmath>
#include <numbers>

namespace imuwb::protocol {

void MotionCalDecoder::feed(std::span<const std::uint8_t> bytes, DecodedBatch& out) {
    lines_.feed(bytes, stats_, [&](const std::string& l) { line(l, out); });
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
        stats_.garbage_bytes += text.size() + 1;
        return;
    }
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
    }
    DecodedSample d;
    d.sample.t_s = NAN;
    const Vec3 a(fields_[0], fields_[1], fields_[2]), g(fields_[3], fields_[4], fields_[5]),
        m(fields_[6], fields_[7], fields_[8]);
    if (raw) {
        d.sample.acc_mps2 = a * (kStandardGravity_mps2 / kMotionCalAccCountsPerG);
        d.sample.gyro_radps = g * (std::numbers::pi / 180.0 / kMotionCalGyroCountsPerDps);
        d.sample.mag_uT = m / kMotionCalMagCountsPerUT;
    } else {
        d.sample.acc_mps2 = a;
        d.sample.gyro_radps = g;
        d.sample.mag_uT = m;
    }
    ++stats_.frames_accepted;
    out.samples.push_back(d);
}

}  // namespace imuwb::protocol
