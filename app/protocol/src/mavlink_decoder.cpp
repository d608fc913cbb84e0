// SPDX-License-Identifier: GPL-3.0-or-later
#include "mavlink_decoder.h"

#include <cmath>
#include <limits>

#include "imuwb/protocol/mavlink.h"

namespace imuwb::protocol {

namespace mv = mavlink;

void MavlinkDecoder::feed(std::span<const std::uint8_t> bytes, DecodedBatch& out) {
    buffer_.insert(buffer_.end(), bytes.begin(), bytes.end());
    while (step(out)) {
    }
    // Keep the buffer from growing: drop what has been consumed.
    if (read_ > 4096 || read_ == buffer_.size()) {
        buffer_.erase(buffer_.begin(), buffer_.begin() + static_cast<std::ptrdiff_t>(read_));
        read_ = 0;
    }
}

bool MavlinkDecoder::step(DecodedBatch& out) {
    while (read_ < buffer_.size() && buffer_[read_] != 0xFE && buffer_[read_] != 0xFD) {
        ++read_;
        ++stats_.garbage_bytes;
        in_sync_ = false;
    }
    const std::size_t available = buffer_.size() - read_;
    if (available == 0) return false;
    const std::uint8_t* f = buffer_.data() + read_;
    const bool v2 = f[0] == 0xFD;
    const std::size_t header = v2 ? 10 : 6;
    if (available < header) return false;
    const std::size_t length = f[1];
    auto skipStart = [&] {
        ++read_;
        ++stats_.garbage_bytes;
        in_sync_ = false;
        return true;
    };
    if (v2 && (f[2] & ~0x01u)) {
        ++stats_.frames_bad_length;  // incompatibility flags this decoder does not know
        return skipStart();
    }
    const std::size_t total = header + length + 2 + (v2 && (f[2] & 0x01u) ? 13 : 0);
    if (available < total) return false;
    const std::uint32_t id = v2 ? (f[7] | f[8] << 8 | f[9] << 16) : f[5];
    const mv::MessageInfo* info = mv::messageInfo(id);
    if (!info) {
        if (!in_sync_) return skipStart();
        read_ += total;  // a message this build does not read, in step: skip it whole
        return true;
    }
    if (v2 ? (length == 0 || length > info->max_length) : length != info->base_length) {
        ++stats_.frames_bad_length;
        return skipStart();
    }
    std::uint16_t crc = mv::crcMcrf4xx(std::span(f + 1, header - 1 + length));
    crc = mv::crcMcrf4xx(std::span(&info->crc_extra, 1), crc);
    if (crc != static_cast<std::uint16_t>(f[header + length] | f[header + length + 1] << 8)) {
        ++stats_.frames_bad_checksum;
        return skipStart();
    }
    const std::uint8_t sequence = v2 ? f[4] : f[2];
    const std::uint16_t source =
        static_cast<std::uint16_t>((v2 ? f[5] : f[3]) << 8 | (v2 ? f[6] : f[4]));
    countSequence(sequence, 8, source);
    std::vector<std::uint8_t> payload(f + header, f + header + length);
    payload.resize(info->max_length, 0);  // v2 trimmed trailing zeros
    read_ += total;
    in_sync_ = true;
    ++stats_.frames_accepted;
    message(id, payload, out);
    return true;
}

void MavlinkDecoder::message(std::uint32_t id, std::vector<std::uint8_t>& p, DecodedBatch& out) {
    using namespace mv;
    const bool imu = id == kRawImu || id == kScaledImu || id == kScaledImu2 || id == kHighresImu;
    if (imu) {
        if (!sample_source_) sample_source_ = id;
        if (*sample_source_ != id) return;
        DecodedSample d;
        if (id == kHighresImu) {
            d.sample.t_s = static_cast<double>(getU64(p, 0)) * 1e-6;
            d.sample.acc_mps2 = Vec3(getF32(p, 8), getF32(p, 12), getF32(p, 16));
            d.sample.gyro_radps = Vec3(getF32(p, 20), getF32(p, 24), getF32(p, 28));
            d.sample.mag_uT = Vec3(getF32(p, 32), getF32(p, 36), getF32(p, 40)) * 100.0;  // gauss
            // temperature [deg C] at 56, valid when fields_updated (60) has bit 12.
            if (getU16(p, 60) & 0x1000u) d.sample.temp_C = getF32(p, 56);
        } else {
            const std::size_t at = id == kRawImu ? 8 : 4;
            d.sample.t_s = id == kRawImu ? static_cast<double>(getU64(p, 0)) * 1e-6
                                         : static_cast<double>(getU32(p, 0)) * 1e-3;
            auto v = [&](std::size_t k) -> Vec3 {
                return Vec3(getI16(p, at + 2 * k), getI16(p, at + 2 * k + 2),
                            getI16(p, at + 2 * k + 4));
            };
            d.sample.acc_mps2 = v(0) * (kStandardGravity_mps2 / 1000.0);  // mG
            d.sample.gyro_radps = v(3) * 1e-3;                            // mrad/s
            d.sample.mag_uT = v(6) * 0.1;                                 // mgauss
            // The extension field temperature [cdegC] (RAW_IMU at 27, SCALED_IMU* at 22);
            // 0 means "not provided" (a sensor at 0 deg C sends 1), as does a v1 frame.
            const std::int16_t centi = getI16(p, id == kRawImu ? 27 : 22);
            if (centi != 0) d.sample.temp_C = centi * 0.01;
        }
        // Outside the session model's range it is not a reading (imu_sample.h).
        if (d.sample.hasTemperature() &&
            (d.sample.temp_C < kMinTemperature_C || d.sample.temp_C > kMaxTemperature_C))
            d.sample.temp_C = std::numeric_limits<double>::quiet_NaN();
        if (!d.sample.acc_mps2.allFinite() || !d.sample.gyro_radps.allFinite() ||
            !d.sample.mag_uT.allFinite()) {
            --stats_.frames_accepted;
            ++stats_.frames_bad_length;
            return;
        }
        out.samples.push_back(d);
    } else if (id == kAttitude) {
        ReferenceAttitude r;
        r.board_time_s = static_cast<double>(getU32(p, 0)) * 1e-3;
        r.attitude = quatFromEuler({getF32(p, 4), getF32(p, 8), getF32(p, 12)});
        if (r.attitude.coeffs().allFinite()) out.references.push_back(r);
    } else if (id == kAttitudeQuaternion) {
        ReferenceAttitude r;
        r.board_time_s = static_cast<double>(getU32(p, 0)) * 1e-3;
        r.attitude = Quat(getF32(p, 4), getF32(p, 8), getF32(p, 12), getF32(p, 16));
        if (r.attitude.coeffs().allFinite() && r.attitude.norm() > 0.5) {
            r.attitude.normalize();
            out.references.push_back(r);
        }
    }
}

}  // namespace imuwb::protocol
