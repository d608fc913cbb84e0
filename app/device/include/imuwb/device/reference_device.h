// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// A reference device on a second port, live (issue 16, the paper's experiment 1): its own
// serial link (own thread), decoder and statistics; aligned with the board continuously; and
// the board's batches joined with the reference's attitude turned into the board's frames.
//
// Alignment: every `realign_interval` a worker thread runs io::alignDevices (clock, mounting,
// heading against the board's main filter) on the last kAlignWindow_s of both streams. Until
// one is accepted, and whenever one is refused (too little motion, motion about one axis),
// alignmentText() says why; a refusal keeps the last accepted alignment in use.
// The two streams' session times start at their own first samples, which may be minutes apart
// (the reference connected later): the host arrival times line them up to within the links'
// latencies first (the least-delayed sample of each), and the rates do the rest (max lag 1 s).
// Joining: the reference's sample for a board instant arrives later than the board's (its
// latency, its rate), so a board sample is held until the reference has passed its instant, or
// for at most kMaxHold_s of board time, then released with the aligned reference (or without).

#include <QFutureWatcher>
#include <QObject>
#include <QTimer>
#include <deque>
#include <memory>
#include <optional>

#include "imuwb/device/filter_bank.h"
#include "imuwb/device/link_pipeline.h"
#include "imuwb/device/serial_link.h"
#include "imuwb/io/device_alignment.h"

namespace imuwb::device {

class ReferenceDevice : public QObject {
    Q_OBJECT
  public:
    static constexpr double kAlignWindow_s = 60.0;  // 5 clock windows: the drift too
    static constexpr double kMinAlignSpan_s = 15.0;
    static constexpr double kMaxHold_s = 0.5;

    explicit ReferenceDevice(QObject* parent = nullptr);
    ~ReferenceDevice() override;
    // Throws std::invalid_argument for an unknown protocol.
    void open(const SerialSettings& settings, const std::string& protocol);
    void close();
    bool isOpen() const { return link_ != nullptr; }
    LinkStatistics statistics() const;
    const QString& port() const { return port_; }
    // The board's batch, in order; it comes out of joined() with the references filled in.
    void boardBatch(const LiveBatch& batch);
    const std::optional<io::StoredAlignment>& alignment() const { return alignment_; }
    // "aligned: clock ..., mounting ..., heading ..." or why not yet.
    const QString& alignmentText() const { return alignment_text_; }
    void setRealignIntervalMs(int ms) { realign_.setInterval(ms); }
    // Runs an alignment now (if none is running); the result comes with alignmentChanged().
    void realign();

  signals:
    void joined(const imuwb::device::LiveBatch& batch);
    void alignmentChanged(const QString& text);
    void connectionChanged(bool connected, const QString& reason);

  private:
    void bytes(const QByteArray& bytes, qint64 host_ns);
    void release(bool everything);
    void alignmentDone();
    std::unique_ptr<SerialLinkThread> link_;
    std::unique_ptr<LinkPipeline> pipeline_;
    QString port_;
    std::vector<StampedSample> decoded_;
    // The last kAlignWindow_s of both, for the next alignment.
    Session board_window_, reference_window_;
    io::ReferenceTrack track_;
    LiveBatch pending_;  // board entries not yet released
    std::optional<io::StoredAlignment> alignment_;
    QString alignment_text_;
    QTimer realign_;
    QFutureWatcher<io::StoredAlignment> worker_;
    // min over the samples of (host arrival - session time) [s], per stream, since the last
    // alignment started; their difference is the coarse clock offset.
    std::optional<double> board_lag_s_, reference_lag_s_;
    double coarse_offset_s_ = 0.0;  // of the running alignment
};

}  // namespace imuwb::device
