// SPDX-License-Identifier: GPL-3.0-or-later
#include "native_decoder.h"

#include <bit>
#include <cmath>

#include "imuwb_frame.h"

namespace imuwb::protocol {

namespace {

// COBS decoding; false for a frame no encoder could have produced.
bool cobsDecode(const std::vector<std::uint8_t>& in, std::vector<std::uint8_t>& out) {
    out.clear();
    std::size_t i = 0;
    while (i < in.size()) {
        const std::uint8_t code = in[i++];
        if (code == 0) return false;
        for (std::uint8_t k = 1; k < code; ++k) {
            if (i >= in.size()) return false;
            out.push_back(in[i++]);
        }
        if (code != 0xFF && i < in.size()) out.push_back(0);
    }
    return true;
}

std::uint32_t u32(const std::uint8_t* p) {
    return static_cast<std::uint32_t>(p[0]) | static_cast<std::uint32_t>(p[1]) << 8 |
           static_cast<std::uint32_t>(p[2]) << 16 | static_cast<std::uint32_t>(p[3]) << 24;
}

double f32(const std::uint8_t* p) { return std::bit_cast<float>(u32(p)); }

}  // namespace

void NativeDecoder::feed(std::span<const std::uint8_t> bytes, DecodedBatch& out) {
    for (const std::uint8_t b : bytes) {
        if (b == 0) {
            frameEnded(out);
            continue;
        }
        if (overflowed_) {
            ++stats_.garbage_bytes;
            continue;
        }
        frame_.push_back(b);
        if (frame_.size() > IMUWB_FRAME_MAX_ENCODED) {
            // No frame is this long: skip to the next delimiter.
            stats_.garbage_bytes += frame_.size();
            frame_.clear();
            overflowed_ = true;
        }
    }
}

void NativeDecoder::frameEnded(DecodedBatch& out) {
    if (overflowed_) {
        overflowed_ = false;
        return;
    }
    if (frame_.empty()) return;
    std::vector<std::uint8_t> p;
    const bool decoded = cobsDecode(frame_, p);
    frame_.clear();
    if (!decoded || p.empty() ||
        !((p[0] == IMUWB_FRAME_TYPE_SAMPLE && p.size() == IMUWB_FRAME_PAYLOAD_SAMPLE) ||
          (p[0] == IMUWB_FRAME_TYPE_SAMPLE_QUAT && p.size() == IMUWB_FRAME_PAYLOAD_SAMPLE_QUAT) ||
          (p[0] == IMUWB_FRAME_TYPE_SAMPLE_TEMP && p.size() == IMUWB_FRAME_PAYLOAD_SAMPLE_TEMP) ||
          (p[0] == IMUWB_FRAME_TYPE_SAMPLE_QUAT_TEMP &&
           p.size() == IMUWB_FRAME_PAYLOAD_SAMPLE_QUAT_TEMP))) {
        ++stats_.frames_bad_length;
        return;
    }
    const std::size_t n = p.size() - 2;
    const std::uint16_t crc = static_cast<std::uint16_t>(p[n] | p[n + 1] << 8);
    if (imuwb_crc16_ccitt(p.data(), n) != crc) {
        ++stats_.frames_bad_checksum;
        return;
    }
    DecodedSample d;
    const std::uint8_t* q = p.data() + 1;
    d.sequence = u32(q);
    const std::uint64_t time_us = u32(q + 4) | static_cast<std::uint64_t>(u32(q + 8)) << 32;
    d.sample.t_s = static_cast<double>(time_us) * 1e-6;
    q += 12;
    for (int i = 0; i < 3; ++i) d.sample.acc_mps2(i) = f32(q + 4 * i);
    for (int i = 0; i < 3; ++i) d.sample.gyro_radps(i) = f32(q + 12 + 4 * i);
    for (int i = 0; i < 3; ++i) d.sample.mag_uT(i) = f32(q + 24 + 4 * i);
    const bool quat =
        p[0] == IMUWB_FRAME_TYPE_SAMPLE_QUAT || p[0] == IMUWB_FRAME_TYPE_SAMPLE_QUAT_TEMP;
    if (quat) d.reference = Quat(f32(q + 36), f32(q + 40), f32(q + 44), f32(q + 48));
    if (p[0] == IMUWB_FRAME_TYPE_SAMPLE_TEMP || p[0] == IMUWB_FRAME_TYPE_SAMPLE_QUAT_TEMP) {
        const double t_C = f32(q + (quat ? 52 : 36));
        // Outside -60..150 deg C (or NaN) it is not a reading: the sample stays, unheated.
        if (t_C >= kMinTemperature_C && t_C <= kMaxTemperature_C) d.sample.temp_C = t_C;
    }
    if (d.reference && !d.reference->coeffs().allFinite()) {
        ++stats_.frames_bad_length;  // a board that sends NaN: a bad field, not a sample
        return;
    }
    ++stats_.frames_accepted;
    countSequence(*d.sequence, 32);  // before: a dropped sample is malformed, not also lost
    if (!acceptReadings(d.sample)) return;
    out.samples.push_back(d);
}

}  // namespace imuwb::protocol
