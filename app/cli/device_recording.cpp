// SPDX-License-Identifier: GPL-3.0-or-later
#include "device_recording.h"

#include <QCoreApplication>
#include <cstdio>

namespace imuwb::cli {

template <class F>
void DeviceRecording::writing(F&& f) {
    try {
        f();
    } catch (const device::RecorderError&) {
        if (QCoreApplication* app = QCoreApplication::instance())
            QMetaObject::invokeMethod(app, &QCoreApplication::quit, Qt::QueuedConnection);
    }
}

DeviceRecording::DeviceRecording(std::string label, const std::string& output_name,
                                 const SessionMetadata& metadata,
                                 const device::SerialSettings& settings,
                                 const std::string& protocol,
                                 const protocol::DecoderOptions& options,
                                 std::optional<std::int64_t> host_origin_ns)
    : label_(std::move(label)),
      pipeline_(protocol, options),
      recorder_(output_name, metadata),
      link_(std::make_unique<device::SerialLinkThread>(settings)),
      raw_origin_ns_(host_origin_ns) {
    if (host_origin_ns) pipeline_.setHostOrigin(*host_origin_ns);
    // Direct: decoded and written in the link's own thread, as the bytes arrive.
    QObject::connect(
        link_->link(), &device::SerialLink::bytesReceived, link_->link(),
        [this](const QByteArray& b, qint64 host_ns) { received(b, host_ns); },
        Qt::DirectConnection);
    QObject::connect(
        link_->link(), &device::SerialLink::stateChanged, link_->link(),
        [this](bool connected, const QString& reason) {
            std::lock_guard lock(mutex_);
            writing([&] { recorder_.flush(); });
            ever_connected_ = ever_connected_ || connected;
            pipeline_.linkState(connected, device::LinkPipeline::nowNs());
            // The port closed by finish() is the recording's own end, not the board's going:
            // the reason it last went (or never opened) stays.
            if (!connected && stopping_) return;
            if (!connected) last_reason_ = reason.toStdString();
            std::fprintf(stderr, "%s%s%s\n", connected ? "connected to " : "disconnected: ",
                         connected ? label_.c_str() : "",
                         connected ? "" : (label_ + ": " + reason.toStdString()).c_str());
        },
        Qt::DirectConnection);
}

DeviceRecording::~DeviceRecording() { finish(); }

void DeviceRecording::start() { link_->start(); }

void DeviceRecording::received(const QByteArray& b, qint64 host_ns) {
    std::lock_guard lock(mutex_);
    if (!raw_origin_ns_) raw_origin_ns_ = host_ns;
    const std::span bytes(reinterpret_cast<const std::uint8_t*>(b.data()),
                          static_cast<std::size_t>(b.size()));
    recorder_.rawBytes(host_ns - *raw_origin_ns_, bytes);
    pipeline_.feed(host_ns, bytes, decoded_);
    for (const auto& s : decoded_)
        recorder_.sample(s.sample, s.reference ? &*s.reference : nullptr, s.host_s);
    decoded_.clear();
    recorder_.noteReadingsCorrectedBy(pipeline_.readingsCorrectedBy());
    // Written as they arrive: a kill -9 loses at most this read.
    writing([&] { recorder_.flush(); });
}

void DeviceRecording::finish() {
    if (finished_) return;
    finished_ = true;
    stopping_ = true;
    link_.reset();  // stops the port and joins its thread: nothing is fed after this
    std::lock_guard lock(mutex_);
    pipeline_.finish(decoded_);  // what the decoder held for the reference after it
    for (const auto& s : decoded_)
        recorder_.sample(s.sample, s.reference ? &*s.reference : nullptr, s.host_s);
    decoded_.clear();
    recorder_.noteReadingsCorrectedBy(pipeline_.readingsCorrectedBy());
    writing([&] { recorder_.close(); });
}

device::LinkStatistics DeviceRecording::statistics() const {
    std::lock_guard lock(mutex_);
    return pipeline_.statistics();
}

std::string DeviceRecording::lastReason() const {
    std::lock_guard lock(mutex_);
    return last_reason_;
}

std::optional<double> DeviceRecording::deviceClockAtFirstSample() const {
    std::lock_guard lock(mutex_);
    return pipeline_.deviceClockAtFirstSample();
}

std::optional<double> DeviceRecording::firstSampleHostS() const {
    std::lock_guard lock(mutex_);
    return pipeline_.firstSampleHostS();
}

}  // namespace imuwb::cli
