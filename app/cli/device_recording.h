// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// One device being recorded by `record`: its serial link in its own thread, and in that thread
// its decoder (LinkPipeline), statistics and recorder (NAME.raw + NAME.csv, recorder.h), so
// several devices record side by side without one's decoding holding up another's reads.

#include <atomic>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

#include "imuwb/device/link_pipeline.h"
#include "imuwb/device/recorder.h"
#include "imuwb/device/serial_link.h"

namespace imuwb::cli {

class DeviceRecording {
  public:
    // `host_origin_ns`: the instant every device's host times count from (LinkPipeline).
    DeviceRecording(std::string label, const std::string& output_name,
                    const SessionMetadata& metadata, const device::SerialSettings& settings,
                    const std::string& protocol, const protocol::DecoderOptions& options,
                    std::optional<std::int64_t> host_origin_ns);
    ~DeviceRecording();
    void start();
    // Stops the link and its thread, then writes what the decoder still held; idempotent.
    void finish();

    device::LinkStatistics statistics() const;
    bool everConnected() const { return ever_connected_; }
    std::string lastReason() const;
    std::optional<double> deviceClockAtFirstSample() const;
    std::optional<double> firstSampleHostS() const;
    const device::Recorder& recorder() const { return recorder_; }
    // After finish(): removes the two files when nothing was recorded (Recorder).
    bool discardIfEmpty() { return recorder_.discardIfEmpty(); }
    const std::string& label() const { return label_; }

  private:
    void received(const QByteArray& bytes, qint64 host_ns);
    // Runs a recorder call; a write that failed (Recorder::failure) ends the run: the event
    // loop is asked to quit, so every device stops, and `record` says why.
    template <class F>
    void writing(F&& f);
    std::string label_;
    mutable std::mutex mutex_;  // the link's thread feeds; the main thread reads statistics
    device::LinkPipeline pipeline_;
    device::Recorder recorder_;
    std::unique_ptr<device::SerialLinkThread> link_;
    std::vector<device::StampedSample> decoded_;
    std::optional<qint64> raw_origin_ns_;
    std::atomic<bool> ever_connected_{false};
    std::atomic<bool> stopping_{false};  // finish() closes the port
    std::string last_reason_;
    bool finished_ = false;
};

}  // namespace imuwb::cli
