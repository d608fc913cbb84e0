// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// The live data path of the GUI, without widgets: a serial port (serial_link.h) -> the
// pipeline (decoder, session clock) -> an optional calibration profile -> the chosen filter ->
// whoever listens (views) and the recorder. Lives in the GUI thread; the port has its own.

#include <QObject>
#include <QTimer>
#include <memory>
#include <optional>

#include "imuwb/attitude_filter.h"
#include "imuwb/calib/calibration_profile.h"
#include "imuwb/device/link_pipeline.h"
#include "imuwb/device/recorder.h"
#include "imuwb/device/serial_link.h"

namespace imuwb::device {

// What one read of the port decoded to, after calibration and the filter.
struct LiveBatch {
    std::vector<ImuSample> samples;               // calibrated
    std::vector<Quat> estimates;                  // the filter's attitude after each
    std::vector<std::optional<Quat>> references;  // the board's reference, when it sends one
};

class LiveSession : public QObject {
    Q_OBJECT
  public:
    explicit LiveSession(QObject* parent = nullptr);
    ~LiveSession() override;

    // Throws std::invalid_argument for an unknown protocol.
    void open(const SerialSettings& settings, const std::string& protocol);
    void close();
    bool isOpen() const { return link_ != nullptr; }
    // Throws std::invalid_argument for an unknown filter; the new filter starts afresh.
    void setFilter(const std::string& name);
    std::string filterName() const;
    void setCalibration(std::optional<calib::CalibrationProfile> profile);
    // Records to NAME.raw / NAME.csv from now on; throws RecorderError.
    void startRecording(const std::string& name);
    void stopRecording();
    bool recording() const { return recorder_ != nullptr; }
    std::uint64_t recordedSamples() const { return recorder_ ? recorder_->samples() : 0; }
    LinkStatistics statistics() const;

  signals:
    void batch(const imuwb::device::LiveBatch& batch);
    void connectionChanged(bool connected, const QString& reason);

  private:
    void bytes(const QByteArray& bytes, qint64 host_ns);
    std::unique_ptr<SerialLinkThread> link_;
    std::unique_ptr<LinkPipeline> pipeline_;
    std::unique_ptr<AttitudeFilter> filter_;
    std::optional<calib::Corrector> calibration_;
    std::unique_ptr<Recorder> recorder_;
    std::optional<qint64> record_t0_;
    QTimer flush_;
    std::vector<StampedSample> decoded_;
    std::string port_;
};

}  // namespace imuwb::device

Q_DECLARE_METATYPE(imuwb::device::LiveBatch)
