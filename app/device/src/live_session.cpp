// SPDX-License-Identifier: GPL-3.0-or-later
#include "imuwb/device/live_session.h"

#include "imuwb/filter_factory.h"
#include "imuwb/io/calibration_json.h"

namespace imuwb::device {

LiveSession::LiveSession(QObject* parent) : QObject(parent), filter_(makeFilter("robust")) {
    flush_.setInterval(50);  // the recorder's crash-safety promise (recorder.h)
    connect(&flush_, &QTimer::timeout, this, [this] {
        if (recorder_) recorder_->flush();
    });
}

LiveSession::~LiveSession() {
    close();
    stopRecording();
}

void LiveSession::open(const SerialSettings& settings, const std::string& protocol) {
    close();
    pipeline_ = std::make_unique<LinkPipeline>(protocol);
    filter_->reset();
    port_ = settings.port.toStdString();
    link_ = std::make_unique<SerialLinkThread>(settings);
    connect(link_->link(), &SerialLink::bytesReceived, this, &LiveSession::bytes);
    connect(link_->link(), &SerialLink::stateChanged, this, [this](bool up, const QString& why) {
        if (recorder_) recorder_->flush();
        emit connectionChanged(up, why);
    });
    link_->start();
}

void LiveSession::close() {
    if (!link_) return;
    link_.reset();
    emit connectionChanged(false, "closed");
}

void LiveSession::setFilter(const std::string& name) { filter_ = makeFilter(name); }

std::string LiveSession::filterName() const { return filter_->name(); }

void LiveSession::setCalibration(std::optional<calib::CalibrationProfile> profile) {
    calibration_.reset();
    if (profile) calibration_.emplace(*profile);
    filter_->reset();
}

void LiveSession::startRecording(const std::string& name) {
    stopRecording();
    recorder_ = std::make_unique<Recorder>(
        name, SessionMetadata{{"board", "serial " + port_},
                              {"source", "imu-workbench live recording, port " + port_},
                              {"recorded_utc", io::utcNowIso8601()}});
    record_t0_.reset();
    flush_.start();
}

void LiveSession::stopRecording() {
    flush_.stop();
    if (recorder_) recorder_->close();
    recorder_.reset();
}

LinkStatistics LiveSession::statistics() const {
    return pipeline_ ? pipeline_->statistics() : LinkStatistics{};
}

void LiveSession::bytes(const QByteArray& b, qint64 host_ns) {
    if (!pipeline_) return;
    const std::span bytes(reinterpret_cast<const std::uint8_t*>(b.data()),
                          static_cast<std::size_t>(b.size()));
    if (recorder_) {
        if (!record_t0_) record_t0_ = host_ns;
        recorder_->rawBytes(host_ns - *record_t0_, bytes);
    }
    decoded_.clear();
    pipeline_->feed(host_ns, bytes, decoded_);
    if (decoded_.empty()) return;
    LiveBatch out;
    for (const StampedSample& s : decoded_) {
        if (recorder_) recorder_->sample(s.sample, s.reference ? &*s.reference : nullptr);
        const ImuSample c = calibration_ ? (*calibration_)(s.sample) : s.sample;
        filter_->update(c);
        out.samples.push_back(c);
        out.estimates.push_back(filter_->attitude());
        out.references.push_back(s.reference);
    }
    emit batch(out);
}

}  // namespace imuwb::device
