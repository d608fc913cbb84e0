// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Replaying a file in the GUI: a recording (.raw, decoded as it was live), a session CSV, a
// BROAD trial (.mat), a PX4 ULog or a MAVLink telemetry log (session_loader.h), played at a
// chosen speed with a playhead that can be moved. The filter bank runs on the samples as they
// are played, as it does live; moving the playhead back, or changing a filter, runs the filters
// again from the start up to the playhead, so what is shown is always what the current
// filters make of the whole trial so far. The reference is the file's truth (simulated data,
// BROAD's optical system) or else its reference attitude (an autopilot's).
//
// That catch-up (after a seek or a refilter) runs on a worker thread on a copy of the filter
// bank: at the end of a BROAD trial it takes 50-85 ms on a quiet machine and up to 190 ms on a
// busy one (bench/replay_refilter.cpp, docs/gui.md), more than the GUI may be blocked. Until
// it is done the views keep what they show and the playhead moves on; then they get
// `restarted`, the context batch, and what was played meanwhile. A new seek or refilter
// cancels the running one.

#include <QElapsedTimer>
#include <QFuture>
#include <QObject>
#include <QTimer>
#include <atomic>
#include <cstdint>
#include <memory>

#include "imuwb/device/filter_bank.h"

namespace imuwb::device {

class ReplaySession : public QObject {
    Q_OBJECT
  public:
    explicit ReplaySession(QObject* parent = nullptr);
    ~ReplaySession() override;
    // Throws std::runtime_error naming the file and what is wrong with it. Starts paused at
    // the beginning.
    void open(const QString& path);
    void close();
    bool isOpen() const { return !session_.samples.empty(); }
    const QString& path() const { return path_; }
    const Session& session() const { return session_; }
    // What the reference is, in words for the user: the file's own description (the session
    // metadata "truth" or "reference": "optical motion capture ...", "PX4's EKF2 ..."), else
    // "true attitude" or "recorded reference"; "" without one, or "none: WHY" when the file
    // says why it has none (a reference device that could not be aligned).
    const std::string& referenceDescription() const { return reference_description_; }
    double startSeconds() const;
    double endSeconds() const;
    double positionSeconds() const { return position_s_; }

    // Changes take effect at the next refilter(); a running catch-up replaces the bank with
    // its copy when it is done.
    FilterBank& filters() { return filters_; }
    // After a change of the filter bank: runs it again from the start to the playhead.
    void refilter();
    // A catch-up is running on the worker thread.
    bool busy() const { return pending_; }

    void play();
    void pause();
    bool playing() const { return timer_.isActive(); }
    // Playback speed, a factor of real time (0.1 .. 100).
    void setSpeed(double factor);
    double speed() const { return speed_; }
    // Moves the playhead (clamped to the file); the views get `contextSeconds` before it.
    void seek(double t_s);
    static constexpr double kContextSeconds = 60.0;

  signals:
    // The views should forget what they show: a new file, a seek, a refilter. A batch with
    // the context before the playhead follows.
    void restarted();
    void batch(const imuwb::device::LiveBatch& batch);
    // Only the samples played (not the context a seek or a refilter sends again): what a
    // consumer that must see every sample once, such as the calibration wizard, listens to.
    void played(const imuwb::device::LiveBatch& batch);
    void positionChanged(double t_s);
    void playingChanged(bool playing);

  private:
    struct CatchUp;
    void tick();
    // Runs the filters over samples [processed_, end) and emits them as played.
    void advanceTo(std::size_t end);
    // Runs `bank` over samples [begin, end) into `out`, the ones from `keep_from_s` on (the
    // others only update the filters); stops early when `cancel` is set.
    void runFilters(FilterBank& bank, std::size_t begin, std::size_t end, double keep_from_s,
                    LiveBatch& out, const std::atomic<bool>* cancel) const;
    // Brings the filters to sample `end` on the worker thread, from the start or from
    // processed_, and sends the views the context before it.
    void startCatchUp(std::size_t end, bool from_start);
    void finishCatchUp(std::uint64_t generation, const std::shared_ptr<CatchUp>& result);
    // Stops a running catch-up and waits for the worker (it checks every 1024 samples).
    void cancelCatchUp();
    std::size_t indexAfter(double t_s) const;
    Session session_;
    std::vector<std::optional<Quat>> reference_;
    std::string reference_description_;
    QString path_;
    FilterBank filters_;
    std::size_t processed_ = 0;
    double position_s_ = 0.0, speed_ = 1.0;
    QTimer timer_;
    QElapsedTimer wall_;
    bool pending_ = false, pending_from_start_ = false;
    std::uint64_t generation_ = 0;
    std::shared_ptr<std::atomic<bool>> cancel_;
    QFuture<void> worker_;
};

}  // namespace imuwb::device
