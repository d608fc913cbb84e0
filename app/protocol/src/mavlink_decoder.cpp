// SPDX-License-Identifier: GPL-3.0-or-later
#include "mavlink_decoder.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

#include "imuwb/protocol/mavlink.h"

namespace imuwb::protocol {

namespace mv = mavlink;

namespace {

constexpr std::size_t kChoiceFrames = 50;
constexpr double kMaxHold_s = 0.5;
// Two clocks closer than this at their first meeting count the same time since boot.
constexpr double kComparableClocks_s = 10.0;

// The sample message preference (header): the first of these wins among the frequent ones.
constexpr std::uint32_t kImuPreference[] = {mv::kHighresImu, mv::kScaledImu, mv::kRawImu,
                                            mv::kScaledImu2};

const char* imuName(std::uint32_t id) {
    switch (id) {
        case mv::kHighresImu:
            return "HIGHRES_IMU";
        case mv::kScaledImu:
            return "SCALED_IMU";
        case mv::kRawImu:
            return "RAW_IMU";
        case mv::kScaledImu2:
            return "SCALED_IMU2";
        default:
            return "?";
    }
}

bool isImu(std::uint32_t id) {
    return std::find(std::begin(kImuPreference), std::end(kImuPreference), id) !=
           std::end(kImuPreference);
}

}  // namespace

MavlinkDecoder::MavlinkDecoder(const DecoderOptions& options) {
    if (options.mavlink_system) {
        if (*options.mavlink_system < 1 || *options.mavlink_system > 255)
            throw std::invalid_argument("--mavlink-system " +
                                        std::to_string(*options.mavlink_system) +
                                        " is outside 1..255");
        wanted_system_ = options.mavlink_system;
    }
    if (!options.mavlink_imu.empty()) {
        for (std::uint32_t id : kImuPreference)
            if (options.mavlink_imu == imuName(id)) wanted_imu_ = id;
        if (!wanted_imu_)
            throw std::invalid_argument("--mavlink-imu '" + options.mavlink_imu +
                                        "' is not one of HIGHRES_IMU, SCALED_IMU, RAW_IMU, "
                                        "SCALED_IMU2");
    }
    if (!options.mavlink_key.empty()) {
        key_ = mv::parseSigningKey(options.mavlink_key);
        if (!key_)
            throw std::invalid_argument(
                "--mavlink-key must be 64 hexadecimal digits (the 32-byte "
                "signing key), got " +
                std::to_string(options.mavlink_key.size()) + " characters");
    }
}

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

void MavlinkDecoder::finish(DecodedBatch& out) {
    if (!choosing_.empty()) choose(out);
    release(out, true);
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
    const bool signed_frame = v2 && (f[2] & 0x01u);
    const std::size_t total = header + length + 2 + (signed_frame ? 13 : 0);
    if (available < total) return false;
    const std::uint32_t id = v2 ? (f[7] | f[8] << 8 | f[9] << 16) : f[5];
    const std::uint8_t sequence = v2 ? f[4] : f[2];
    const Sender sender = static_cast<Sender>((v2 ? f[5] : f[3]) << 8 | (v2 ? f[6] : f[4]));
    const mv::MessageInfo* info = mv::messageInfo(id);
    if (!info) {
        // In step, a message this build does not read is skipped whole, but only when the skip
        // lands on the next frame's start byte (wait for that byte to tell).
        if (!in_sync_) return skipStart();
        if (available < total + 1) return false;
        const std::uint8_t next = f[total];
        if (next != 0xFE && next != 0xFD) return skipStart();
        stats_.link_frames_lost += sequenceGap(sequence, 8, sender);
        read_ += total;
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
    stats_.link_frames_lost += sequenceGap(sequence, 8, sender);
    if (key_) {
        if (!authentic(f, total, signed_frame, sender)) {
            read_ += total;  // an intact frame, not to be taken
            in_sync_ = true;
            return true;
        }
    } else if (signed_frame) {
        ++stats_.signatures_unverified;
    }
    std::vector<std::uint8_t> payload(f + header, f + header + length);
    payload.resize(info->max_length, 0);  // v2 trimmed trailing zeros
    read_ += total;
    in_sync_ = true;
    ++stats_.frames_accepted;
    message(sender, id, payload, out);
    return true;
}

bool MavlinkDecoder::authentic(const std::uint8_t* f, std::size_t total, bool signed_frame,
                               Sender sender) {
    if (!signed_frame) {
        ++stats_.frames_unsigned;
        return false;
    }
    const std::uint8_t* trailer = f + total - mv::kSignatureLength;
    const auto expected = mv::signature(*key_, std::span(f, total - 6));
    if (!std::equal(expected.begin(), expected.end(), trailer + 7)) {
        ++stats_.signatures_bad;
        return false;
    }
    std::uint64_t timestamp = 0;
    for (int i = 5; i >= 0; --i) timestamp = timestamp << 8 | trailer[1 + i];
    const std::uint32_t stream = static_cast<std::uint32_t>(sender) << 8 | trailer[0];
    const auto last = last_timestamp_.find(stream);
    if (last != last_timestamp_.end() && timestamp <= last->second) {
        ++stats_.signatures_replayed;
        return false;
    }
    last_timestamp_[stream] = timestamp;
    ++stats_.signatures_verified;
    return true;
}

void MavlinkDecoder::message(Sender sender, std::uint32_t id, std::vector<std::uint8_t>& p,
                             DecodedBatch& out) {
    using namespace mv;
    if (isImu(id)) {
        DecodedSample d;
        if (id == kHighresImu) {
            d.sample.t_s = static_cast<double>(getU64(p, 0)) * 1e-6;
            d.sample.acc_mps2 = Vec3(getF32(p, 8), getF32(p, 12), getF32(p, 16));
            d.sample.gyro_radps = Vec3(getF32(p, 20), getF32(p, 24), getF32(p, 28));
            // fields_updated (60): which fields changed since the last message. The
            // magnetometer's (bits 6-8) repeat the old value otherwise: no reading then (zero,
            // imu_sample.h). A sender that leaves the whole bitmap at 0 does not use it.
            const std::uint16_t updated = getU16(p, 60);
            constexpr std::uint16_t kMagUpdated = 0x1C0u;
            if (updated == 0 || (updated & kMagUpdated) != 0)
                d.sample.mag_uT = Vec3(getF32(p, 32), getF32(p, 36), getF32(p, 40)) * 100.0;  // G
            // temperature [deg C] at 56, valid with bit 12.
            if (updated & 0x1000u) d.sample.temp_C = getF32(p, 56);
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
        if (!acceptReadings(d.sample)) return;
        imu(sender, id, d, out);
    } else if (id == kAttitude) {
        ReferenceAttitude r;
        r.board_time_s = static_cast<double>(getU32(p, 0)) * 1e-3;
        r.attitude = quatFromEuler({getF32(p, 4), getF32(p, 8), getF32(p, 12)});
        if (r.attitude.coeffs().allFinite()) reference(sender, id, r, out);
    } else if (id == kAutopilotVersion) {
        identity(sender, p);
    } else if (id == kParamValue) {
        // param_value (float) at 0, param_count and param_index (u16) at 4 and 6, param_id
        // (char[16], not terminated when 16 long) at 8, param_type (u8) at 24.
        std::string name(reinterpret_cast<const char*>(p.data()) + 8, 16);
        name.resize(std::min(name.find('\0'), name.size()));
        // An autopilot has about a thousand; a stream that sends ever new names is not one, and
        // what it holds stays bounded (the ones it had are still updated).
        constexpr std::size_t kMaxParametersPerSender = 10000;
        auto& of_sender = parameters_[sender];
        if (!name.empty() &&
            (of_sender.size() < kMaxParametersPerSender || of_sender.count(name) != 0))
            of_sender[name] = {getU32(p, 0), p[24]};
    } else if (id == kHeartbeat) {
        autopilot_[sender] = p[5];  // type at 4, autopilot at 5 (after custom_mode, uint32)
    } else if (id == kAttitudeQuaternion) {
        ReferenceAttitude r;
        r.board_time_s = static_cast<double>(getU32(p, 0)) * 1e-3;
        r.attitude = Quat(getF32(p, 4), getF32(p, 8), getF32(p, 12), getF32(p, 16));
        if (r.attitude.coeffs().allFinite() && r.attitude.norm() > 0.5) {
            r.attitude.normalize();
            reference(sender, id, r, out);
        }
    }
}

std::string MavlinkDecoder::readingsCorrectedBy() const {
    // ArduPilot's RAW_IMU is its SCALED_IMU, the sensors scaled and corrected by its calibration
    // (ArduPilot/mavlink#423, 2025), as are PX4's HIGHRES_IMU (sensor_combined) and SCALED_IMU
    // (vehicle_imu). A HEARTBEAT of another component of the same system (a companion computer,
    // a gimbal) says nothing of the IMU's.
    if (!source_) return {};
    const auto it = autopilot_.find(*source_);
    if (it == autopilot_.end()) return {};
    if (it->second == mv::kAutopilotArduPilot)
        return std::string(kAutopilotCalibration) + ": ArduPilot streams its sensors corrected";
    if (it->second == mv::kAutopilotPx4)
        return std::string(kAutopilotCalibration) + ": PX4 streams its sensors corrected";
    return {};
}

std::vector<StreamParameter> MavlinkDecoder::parameters() const {
    std::vector<StreamParameter> out;
    if (!source_) return out;
    const auto it = parameters_.find(*source_);
    if (it == parameters_.end()) return out;
    const auto autopilot = autopilot_.find(*source_);
    // MAV_PARAM_TYPE 1..8 are integers, 9 REAL32. PX4 puts an integer's bytes into the float
    // field (MAV_PROTOCOL_CAPABILITY_PARAM_ENCODE_BYTEWISE); ArduPilot sends its value as a
    // float (C cast), as does a sender that names no autopilot.
    const bool bytewise = autopilot != autopilot_.end() && autopilot->second == mv::kAutopilotPx4;
    for (const auto& [name, w] : it->second) {
        StreamParameter sp;
        sp.name = name;
        sp.integer = w.type >= 1 && w.type <= 8;
        const float as_float = std::bit_cast<float>(w.bits);
        if (sp.integer && bytewise) {
            switch (w.type) {
                case 1:
                    sp.value = static_cast<std::uint8_t>(w.bits);
                    break;
                case 2:
                    sp.value = static_cast<std::int8_t>(w.bits & 0xFF);
                    break;
                case 3:
                    sp.value = static_cast<std::uint16_t>(w.bits);
                    break;
                case 4:
                    sp.value = static_cast<std::int16_t>(w.bits & 0xFFFF);
                    break;
                case 5:
                    sp.value = w.bits;
                    break;
                default:
                    sp.value = static_cast<std::int32_t>(w.bits);
                    break;
            }
        } else {
            sp.value = as_float;
        }
        out.push_back(std::move(sp));
    }
    return out;
}

void MavlinkDecoder::identity(Sender sender, const std::vector<std::uint8_t>& p) {
    // The session's vehicle only (its system id; its IMU's sender once chosen). AUTOPILOT_VERSION:
    // uid (uint64) at 8; the v2 extension uid2 (18 bytes) at 60 supersedes it when non-zero.
    const int system = sender >> 8;
    if (source_ ? system != (*source_ >> 8) : (wanted_system_ && system != *wanted_system_)) return;
    static constexpr char kHex[] = "0123456789abcdef";
    auto hex = [&](std::size_t from, std::size_t n) {
        std::string s;
        bool any = false;
        for (std::size_t i = from; i < from + n; ++i) {
            any = any || p[i] != 0;
            s += kHex[p[i] >> 4];
            s += kHex[p[i] & 0x0F];
        }
        return any ? s : std::string();
    };
    if (const std::string uid2 = hex(60, 18); !uid2.empty()) {
        device_identity_ = "mavlink-uid2:" + uid2;
    } else if (mavlink::getU64(p, 8) != 0) {
        // Printed most significant byte first, as QGroundControl and MAVProxy show it.
        char text[17];
        std::snprintf(text, sizeof text, "%016llx",
                      static_cast<unsigned long long>(mavlink::getU64(p, 8)));
        device_identity_ = std::string("mavlink-uid:") + text;
    }
}

void MavlinkDecoder::imu(Sender sender, std::uint32_t id, const DecodedSample& d,
                         DecodedBatch& out) {
    ++imu_frames_[sender][id];
    if (!source_) {
        if (wanted_system_ && (sender >> 8) != *wanted_system_) return;
        if (wanted_imu_ && id != *wanted_imu_) return;
        source_ = sender;
        if (wanted_imu_) imu_message_ = wanted_imu_;
    }
    if (sender != *source_) return;
    if (!imu_message_) {
        choosing_.emplace_back(id, d);
        if (choosing_.size() >= kChoiceFrames) choose(out);
        return;
    }
    if (id == *imu_message_) accept(d, out);
}

void MavlinkDecoder::choose(DecodedBatch& out) {
    std::map<std::uint32_t, std::size_t> count;
    for (const auto& [id, d] : choosing_) ++count[id];
    std::size_t most = 0;
    for (const auto& [id, n] : count) most = std::max(most, n);
    for (std::uint32_t id : kImuPreference)
        if (!imu_message_ && 2 * count[id] >= most && count[id] > 0) imu_message_ = id;
    std::vector<std::pair<std::uint32_t, DecodedSample>> taken = std::move(choosing_);
    choosing_.clear();
    for (const auto& [id, d] : taken)
        if (id == *imu_message_) {
            countByClock(d.sample.t_s);
            held_.push_back(d);
        }
    release(out, false);  // once all are held: the references they need are still kept
}

void MavlinkDecoder::accept(const DecodedSample& d, DecodedBatch& out) {
    countByClock(d.sample.t_s);
    held_.push_back(d);
    release(out, false);
}

void MavlinkDecoder::reference(Sender sender, std::uint32_t id, const ReferenceAttitude& r,
                               DecodedBatch& out) {
    const int system = sender >> 8;
    const int wanted = source_ ? (*source_ >> 8) : wanted_system_.value_or(-1);
    if (wanted >= 0 && system != wanted) return;
    // The source's own component takes over from another of its system, once.
    if (!reference_sender_ || (source_ && sender == *source_ && *reference_sender_ != sender)) {
        reference_sender_ = sender;
        reference_message_ = id;
        references_.clear();
    }
    if (sender != *reference_sender_ || id != *reference_message_) return;
    if (!references_.empty() && r.board_time_s < references_.back().board_time_s) {
        // The autopilot rebooted, and its attitude restarted anywhere: what waits is taken with
        // the old boot's references, none after its last (they were given the new boot's
        // first, 0.05 rad off here and anything on a real reboot).
        // The new boot's samples already held (their clock is back too) wait for its own.
        const double old_last_s = references_.back().board_time_s;
        release(out, false);
        while (!held_.empty() && held_.front().sample.t_s >= old_last_s) {
            out.samples.push_back(held_.front());
            held_.pop_front();
        }
        references_.clear();
    }
    references_.push_back(r);
    out.references.push_back(r);
    release(out, false);
}

void MavlinkDecoder::release(DecodedBatch& out, bool all) {
    while (!held_.empty()) {
        DecodedSample& d = held_.front();
        if (references_.empty()) {
            out.samples.push_back(d);  // no reference (yet): nothing to wait for
            held_.pop_front();
            continue;
        }
        const double t = d.sample.t_s;
        if (!clocks_comparable_)
            clocks_comparable_ =
                std::abs(t - references_.back().board_time_s) < kComparableClocks_s;
        if (!*clocks_comparable_) {
            d.reference = references_.back().attitude;  // arrival order
        } else if (t < references_.front().board_time_s) {
            // Before the first reference: none (the trace starts with the autopilot's).
        } else if (references_.back().board_time_s >= t) {
            // The references either side of t.
            std::size_t k = 0;
            while (k + 1 < references_.size() && references_[k + 1].board_time_s < t) ++k;
            const ReferenceAttitude& a = references_[k];
            const ReferenceAttitude* b = k + 1 < references_.size() ? &references_[k + 1] : &a;
            const double span = b->board_time_s - a.board_time_s;
            const double u = span > 0.0 ? std::clamp((t - a.board_time_s) / span, 0.0, 1.0) : 0.0;
            d.reference = a.attitude.slerp(u, b->attitude);
            // References before the one at or below t are not needed again.
            while (k-- > 0) references_.pop_front();
        } else if (all || t - references_.back().board_time_s > kMaxHold_s) {
            d.reference = references_.back().attitude;  // the reference stream stopped
        } else {
            return;  // wait for the reference after this sample
        }
        out.samples.push_back(d);
        held_.pop_front();
    }
    // Keep what a sample still waiting could need: all of it while the sample message is being
    // chosen (at most 50 frames), else the last few.
    if (choosing_.empty())
        while (references_.size() > 4) references_.pop_front();
}

std::string MavlinkDecoder::describe() const {
    std::string text;
    if (source_) {
        text = "system " + std::to_string(*source_ >> 8) + " component " +
               std::to_string(*source_ & 0xFF) +
               (imu_message_ ? std::string(", ") + imuName(*imu_message_) : std::string());
    }
    std::string others;
    for (const auto& [sender, messages] : imu_frames_)
        for (const auto& [id, n] : messages) {
            if (source_ && sender == *source_ && imu_message_ && id == *imu_message_) continue;
            others += (others.empty() ? "" : ", ") + std::string(imuName(id)) + " from system " +
                      std::to_string(sender >> 8) + " component " + std::to_string(sender & 0xFF) +
                      " (" + std::to_string(n) + ")";
        }
    if (!others.empty()) text += (text.empty() ? "" : "; ") + std::string("not used: ") + others;
    auto add = [&text](std::uint64_t n, const char* what) {
        if (n > 0) text += (text.empty() ? "" : "; ") + std::to_string(n) + what;
    };
    add(stats_.signatures_unverified, " signed frames taken without verifying the signature");
    add(stats_.signatures_verified, " signatures verified");
    add(stats_.signatures_bad, " frames dropped: not signed with the key");
    add(stats_.signatures_replayed, " frames dropped: signature timestamp not after the last");
    add(stats_.frames_unsigned, " unsigned frames dropped (a key was given)");
    return text;
}

}  // namespace imuwb::protocol
