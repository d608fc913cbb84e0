// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// The live data path of the GUI, without widgets: a serial port (serial_link.h) -> the
// pipeline (decoder, session clock) -> the filter bank (calibration, one or two filters,
// filter_bank.h) -> whoever listens (views) and the recorder. Lives in the GUI thread; the
// port has its own.

#include <QObject>
#include <QTimer>
#include <memory>
#include <optional>

#include "imuwb/device/calibration_echo.h"
#include "imuwb/device/filter_bank.h"
#include "imuwb/device/link_pipeline.h"
#include "imuwb/device/recorder.h"
#include "imuwb/device/serial_link.h"

namespace imuwb::device {

class LiveSession : public QObject {
    Q_OBJECT
  public:
    explicit LiveSession(QObject* parent = nullptr);
    ~LiveSession() override;

    // Throws std::invalid_argument for an unknown protocol, a baud rate (requireBaudInRange) or
    // options out of range; the session open before stays open then.
    void open(const SerialSettings& settings, const std::string& protocol,
              const protocol::DecoderOptions& options = {});
    void close();
    bool isOpen() const { return link_ != nullptr; }
    // The calibration and the filters; changes take effect from the next sample.
    FilterBank& filters() { return filters_; }
    // Records to NAME.raw / NAME.csv from now on; throws RecorderError.
    void startRecording(const std::string& name);
    // False when its last write failed (recordingFailed said why).
    bool stopRecording();
    bool recording() const { return recorder_ != nullptr; }
    std::uint64_t recordedSamples() const { return recorder_ ? recorder_->samples() : 0; }
    LinkStatistics statistics() const;
    // What corrected the readings, where the stream says (LinkPipeline::readingsCorrectedBy),
    // without the rest of the statistics: read on every batch.
    std::string readingsCorrectedBy() const;
    // How the sensor sits on the board (board_rotation.h): every decoded sample is turned into
    // body axes before the recorder, the calibration and the filters see it; a recording says
    // so in its metadata ("board_rotation").
    void setBoardRotation(const calib::BoardRotation& rotation) { board_rotation_ = rotation; }
    const calib::BoardRotation& boardRotation() const { return board_rotation_; }
    // Sends the profile as MotionCal's calibration packet, again every second until the echo
    // matches (CalibrationEchoCheck); calibrationEcho() reports the match, or after `timeout_ms`
    // the last echo that did not match or that none came (or that the port went away and did not
    // come back). Throws io::ExportError for a profile
    // the packet cannot carry, std::logic_error when not connected.
    void sendCalibration(const calib::CalibrationProfile& profile, int timeout_ms = 5000);

  signals:
    void batch(const imuwb::device::LiveBatch& batch);
    void connectionChanged(bool connected, const QString& reason);
    // `verified`: the echo matched; `message` says what happened.
    void calibrationEcho(bool verified, const QString& message);
    // A write of the recording failed (a full disk): the recording stopped, `reason` says why.
    void recordingFailed(const QString& reason);

  private:
    void bytes(const QByteArray& bytes, qint64 host_ns);
    void flushRecording();
    void sendCalibrationPacket();
    std::unique_ptr<SerialLinkThread> link_;
    std::unique_ptr<LinkPipeline> pipeline_;
    FilterBank filters_;
    std::unique_ptr<Recorder> recorder_;
    std::optional<qint64> record_t0_;
    QTimer flush_, echo_timeout_, echo_resend_;
    std::optional<CalibrationEchoCheck> echo_;
    std::vector<StampedSample> decoded_;
    std::string port_;
    QString link_down_reason_;  // why the link is down; empty while it is up
    calib::BoardRotation board_rotation_;
};

}  // namespace imuwb::device
