// SPDX-License-Identifier: GPL-3.0-or-later
#include "imuwb/device/live_session.h"

#include <QSignalBlocker>
#include <stdexcept>

#include "imuwb/io/calibration_json.h"

namespace imuwb::device {

LiveSession::LiveSession(QObject* parent) : QObject(parent) {
    flush_.setInterval(50);  // the recorder's crash-safety promise (recorder.h)
    connect(&flush_, &QTimer::timeout, this, &LiveSession::flushRecording);
    echo_timeout_.setSingleShot(true);
    connect(&echo_timeout_, &QTimer::timeout, this, [this] {
        if (!echo_) return;
        const std::string verdict = echo_->verdictWithoutMatch();
        const bool echoed = echo_->echoed();
        echo_.reset();
        echo_resend_.stop();
        // A port that went away (unplugged) and did not come back says nothing of the board's
        // echo.
        if (!link_down_reason_.isEmpty()) {
            emit calibrationEcho(false, "not verified: the port went away (" + link_down_reason_ +
                                            ") and did not come back");
            return;
        }
        // A board that echoed something else does echo: only silence may be a board that
        // does not speak the protocol.
        emit calibrationEcho(false, QString::fromStdString(verdict) +
                                        (echoed ? ""
                                                : " (boards that speak MotionCal's protocol echo "
                                                  "the packet; this one may not)"));
    });
    echo_resend_.setInterval(CalibrationEchoCheck::kResendInterval_ms);
    connect(&echo_resend_, &QTimer::timeout, this, &LiveSession::sendCalibrationPacket);
}

LiveSession::~LiveSession() {
    close();
    const QSignalBlocker quiet(this);  // nothing to tell a window that is going too
    stopRecording();
}

void LiveSession::open(const SerialSettings& settings, const std::string& protocol,
                       const protocol::DecoderOptions& options) {
    requireBaudInRange(settings.baud);
    auto pipeline = std::make_unique<LinkPipeline>(protocol, options);  // throws before closing
    close();
    pipeline_ = std::move(pipeline);
    filters_.reset();
    port_ = settings.port.toStdString();
    link_down_reason_.clear();
    link_ = std::make_unique<SerialLinkThread>(settings);
    connect(link_->link(), &SerialLink::bytesReceived, this, &LiveSession::bytes);
    connect(link_->link(), &SerialLink::stateChanged, this, [this](bool up, const QString& why) {
        flushRecording();
        link_down_reason_ = up ? QString() : why;
        if (pipeline_) pipeline_->linkState(up, LinkPipeline::nowNs());
        // A packet waiting for its echo goes out as soon as the port is (again) open, not at the
        // next resend.
        if (up && echo_) sendCalibrationPacket();
        emit connectionChanged(up, why);
    });
    link_->start();
}

void LiveSession::close() {
    if (!link_) return;
    link_.reset();
    emit connectionChanged(false, "closed");
}

void LiveSession::startRecording(const std::string& name) {
    stopRecording();
    SessionMetadata metadata{{"board", "serial " + port_},
                             {"source", "imu-workbench live recording, port " + port_},
                             {"recorded_utc", io::utcNowIso8601()}};
    if (!board_rotation_.isIdentity())
        metadata.emplace_back("board_rotation", board_rotation_.spec);
    recorder_ = std::make_unique<Recorder>(name, metadata);
    record_t0_.reset();
    flush_.start();
}

bool LiveSession::stopRecording() {
    flush_.stop();
    std::unique_ptr<Recorder> recorder = std::move(recorder_);
    if (!recorder) return true;
    try {
        recorder->close();
    } catch (const RecorderError& e) {
        emit recordingFailed(QString::fromStdString(e.what()));
        return false;
    }
    return true;
}

void LiveSession::flushRecording() {
    if (!recorder_) return;
    try {
        recorder_->flush();
    } catch (const RecorderError& e) {
        const QString reason = QString::fromStdString(e.what());
        flush_.stop();
        recorder_.reset();  // what was written stays: whole records and lines
        emit recordingFailed(reason);
    }
}

std::string LiveSession::readingsCorrectedBy() const {
    return pipeline_ ? pipeline_->readingsCorrectedBy() : std::string();
}

LinkStatistics LiveSession::statistics() const {
    return pipeline_ ? pipeline_->statistics() : LinkStatistics{};
}

void LiveSession::sendCalibration(const calib::CalibrationProfile& profile, int timeout_ms) {
    if (!link_) throw std::logic_error("not connected to a board");
    echo_.emplace(profile);
    sendCalibrationPacket();
    echo_resend_.start();
    echo_timeout_.start(timeout_ms);
}

void LiveSession::sendCalibrationPacket() {
    if (!link_ || !echo_) return;
    const auto& p = echo_->packet();
    QMetaObject::invokeMethod(link_->link(), "send", Qt::QueuedConnection,
                              Q_ARG(QByteArray, QByteArray(reinterpret_cast<const char*>(p.data()),
                                                           static_cast<qsizetype>(p.size()))));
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
    for (const std::string& m : pipeline_->takeMessages()) {
        if (!echo_ || !echo_->feed(m)) continue;
        echo_.reset();
        echo_timeout_.stop();
        echo_resend_.stop();
        emit calibrationEcho(true, "the board echoed the calibration: verified");
    }
    if (decoded_.empty()) return;
    if (!board_rotation_.isIdentity())
        for (StampedSample& s : decoded_) s.sample = board_rotation_.apply(s.sample);
    LiveBatch out;
    for (const StampedSample& s : decoded_) {
        if (recorder_) recorder_->sample(s.sample, s.reference ? &*s.reference : nullptr, s.host_s);
        filters_.process(s.sample, s.reference, out);
    }
    filters_.noteLearned(out);
    if (recorder_) recorder_->noteReadingsCorrectedBy(pipeline_->readingsCorrectedBy());
    flushRecording();  // as they arrive: a crash loses at most this read (recorder.h)
    emit batch(out);
}

}  // namespace imuwb::device
