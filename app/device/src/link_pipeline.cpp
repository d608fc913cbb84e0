// SPDX-License-Identifier: GPL-3.0-or-later
#include "imuwb/device/link_pipeline.h"

#include <algorithm>
#include <stdexcept>

namespace imuwb::device {

namespace {
constexpr std::size_t kDetectionBytes = 2048;
constexpr std::int64_t kDetectionNs = 1'000'000'000;
}  // namespace

namespace {
protocol::DecoderOptions asciiColumns(const std::string& columns) {
    protocol::DecoderOptions o;
    o.ascii_columns = columns;
    return o;
}
}  // namespace

LinkPipeline::LinkPipeline(const std::string& protocol, const std::string& ascii_columns, bool live)
    : LinkPipeline(protocol, asciiColumns(ascii_columns), live) {}

LinkPipeline::LinkPipeline(const std::string& protocol, const protocol::DecoderOptions& options,
                           bool live)
    : options_(options), live_(live) {
    if (protocol != "auto") {
        decoder_ = protocol::makeDecoder(protocol, options);
        if (!decoder_)
            throw std::invalid_argument("unknown protocol '" + protocol + "' (" +
                                        protocol::protocolChoices() + ")");
        stats_.protocol = protocol;
    } else {
        // The options are checked now, not when the format is detected seconds later.
        for (const auto& name : protocol::decoderNames())
            (void)protocol::makeDecoder(name, options);
    }
}

void LinkPipeline::feed(std::int64_t host_ns, std::span<const std::uint8_t> bytes,
                        std::vector<StampedSample>& out) {
    if (!origin_ns_) origin_ns_ = host_ns;
    stats_.bytes += bytes.size();
    if (!decoder_) {
        if (!detection_start_ns_) detection_start_ns_ = host_ns;
        detection_.insert(detection_.end(), bytes.begin(), bytes.end());
        const auto found = protocol::detectProtocol(detection_);
        const bool enough =
            detection_.size() >= kDetectionBytes || host_ns - *detection_start_ns_ >= kDetectionNs;
        if (!found || (!enough && detection_.size() < 256)) {
            if (enough) {
                detection_dropped_ += detection_.size() - 256;
                stats_.garbage_bytes = detection_dropped_;
                detection_.erase(detection_.begin(), detection_.end() - 256);
            }
            return;
        }
        decoder_ = protocol::makeDecoder(*found, options_);
        stats_.protocol = *found;
        const std::vector<std::uint8_t> first = std::move(detection_);
        detection_.clear();
        decode(host_ns, first, out);
    } else {
        decode(host_ns, bytes, out);
    }
    // Rates over the last second.
    if (!window_.empty())
        stats_.longest_silence_s =
            std::max(stats_.longest_silence_s,
                     static_cast<double>(host_ns - std::get<0>(window_.back())) * 1e-9);
    window_.emplace_back(host_ns, stats_.samples, stats_.bytes);
    while (window_.size() > 2 && host_ns - std::get<0>(window_.front()) > 1'000'000'000)
        window_.pop_front();
    const auto& [t0, s0, b0] = window_.front();
    const double span = static_cast<double>(host_ns - t0) * 1e-9;
    if (span > 0.1) {
        stats_.samples_per_s = static_cast<double>(stats_.samples - s0) / span;
        stats_.bytes_per_s = static_cast<double>(stats_.bytes - b0) / span;
    }
}

void LinkPipeline::decode(std::int64_t host_ns, std::span<const std::uint8_t> bytes,
                          std::vector<StampedSample>& out) {
    batch_.clear();
    decoder_->feed(bytes, batch_);
    take(host_ns, out);
}

void LinkPipeline::linkState(bool connected, std::int64_t host_ns) {
    if (!connected) {
        if (!down_since_ns_ && origin_ns_) down_since_ns_ = host_ns;  // only once data came
        return;
    }
    if (down_since_ns_) {
        ++stats_.outages;
        stats_.outage_s += static_cast<double>(host_ns - *down_since_ns_) * 1e-9;
        down_since_ns_.reset();
        clock_.linkReopened();
    }
}

void LinkPipeline::finish(std::vector<StampedSample>& out) {
    if (!decoder_ || !last_host_ns_) return;
    batch_.clear();
    decoder_->finish(batch_);
    take(*last_host_ns_, out);
}

void LinkPipeline::take(std::int64_t host_ns, std::vector<StampedSample>& out) {
    last_host_ns_ = host_ns;
    const double host_s = static_cast<double>(host_ns - *origin_ns_) * 1e-9;
    if (!first_sample_host_s_ && !batch_.samples.empty()) first_sample_host_s_ = host_s;
    for (std::size_t i = 0; i < batch_.samples.size(); ++i) {
        const protocol::DecodedSample& d = batch_.samples[i];
        StampedSample s;
        s.sample = d.sample;
        s.sample.t_s = clock_.stamp(d.sample.t_s, host_s, i, batch_.samples.size());
        s.reference = d.reference;
        s.host_s = host_s;
        out.push_back(s);
    }
    messages_.insert(messages_.end(), batch_.messages.begin(), batch_.messages.end());
    stats_.samples += batch_.samples.size();
    const protocol::DecoderStats& d = decoder_->stats();
    stats_.rejected_frames = d.rejected();
    stats_.garbage_bytes = d.garbage_bytes + detection_dropped_;
    stats_.samples_lost = d.samples_lost;
    stats_.link_frames_lost = d.link_frames_lost;
    stats_.signatures_unverified = d.signatures_unverified;
    stats_.signatures_verified = d.signatures_verified;
    stats_.signatures_refused = d.signatures_bad + d.signatures_replayed + d.frames_unsigned;
    stats_.samples_flagged = d.samples_flagged;
    stats_.source = decoder_->describe();
    stats_.references_not_kept = d.references_alone;
    if (d.references_alone > 0)
        stats_.source += (stats_.source.empty() ? "" : "; ") + std::to_string(d.references_alone) +
                         " attitudes came without IMU readings and are not kept";
    stats_.device_identity = decoder_->deviceIdentity();
    stats_.readings_corrected_by = readingsCorrectedBy();
    if (live_ && !batch_.samples.empty()) {
        stats_.latency_ms_last = static_cast<double>(nowNs() - host_ns) * 1e-6;
        stats_.latency_ms_max = std::max(stats_.latency_ms_max, stats_.latency_ms_last);
    }
}

std::string LinkPipeline::readingsCorrectedBy() const {
    return decoder_ ? decoder_->readingsCorrectedBy() : std::string();
}

LinkStatistics LinkPipeline::statistics() const {
    return live_ && !window_.empty() ? statistics(nowNs()) : stats_;
}

LinkStatistics LinkPipeline::statistics(std::int64_t now_ns) const {
    LinkStatistics s = stats_;
    if (window_.empty()) return s;
    s.silent_s = std::max(0.0, static_cast<double>(now_ns - std::get<0>(window_.back())) * 1e-9);
    s.longest_silence_s = std::max(s.longest_silence_s, s.silent_s);
    if (s.silent_s > 1.0) s.samples_per_s = s.bytes_per_s = 0.0;  // nothing in the last second
    return s;
}

std::vector<std::string> LinkPipeline::takeMessages() {
    std::vector<std::string> m = std::move(messages_);
    messages_.clear();
    return m;
}

}  // namespace imuwb::device
