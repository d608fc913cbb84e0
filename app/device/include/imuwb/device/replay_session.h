// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Replaying a file in the GUI: a recording (.raw, decoded as it was live), a session CSV, a
// BROAD trial (.mat), a PX4 ULog or a MAVLink telemetry log (session_loader.h), played at a
// chosen speed with a playhead that can be moved. The filter bank runs on the samples as they
// are played, as it does live; moving the playhead back, or changing a filter, runs the filters
// again from the start up to the playhead, so what is shown is always what the current
// filters make of the whole trial so far. The reference is the file's truth (simulated data,
// BROAD's optical system) or else its reference attitude (an autopilot's).

#include <QElapsedTimer>
#include <QObject>
#include <QTimer>

#include "imuwb/device/filter_bank.h"

namespace imuwb::device {

class ReplaySession : public QObject {
    Q_OBJECT
  public:
    explicit ReplaySession(QObject* parent = nullptr);
    // Throws std::runtime_error naming the file and what is wrong with it. Starts paused at
    // the beginning.
    void open(const QString& path);
    void close();
    bool isOpen() const { return !session_.samples.empty(); }
    const QString& path() const { return path_; }
    const Session& session() const { return session_; }
    // What the reference is ("truth", "reference" or "" without one).
    const std::string& referenceKind() const { return reference_kind_; }
    double startSeconds() const;
    double endSeconds() const;
    double positionSeconds() const { return position_s_; }

    FilterBank& filters() { return filters_; }
    // After a change of the filter bank: runs it again from the start to the playhead.
    void refilter();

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
    void tick();
    // Runs the filters over samples [processed_, end) and emits them, the last
    // kContextSeconds of them when `context_only`.
    void advanceTo(std::size_t end, bool context_only);
    std::size_t indexAfter(double t_s) const;
    Session session_;
    std::vector<std::optional<Quat>> reference_;
    std::string reference_kind_;
    QString path_;
    FilterBank filters_;
    std::size_t processed_ = 0;
    double position_s_ = 0.0, speed_ = 1.0;
    QTimer timer_;
    QElapsedTimer wall_;
};

}  // namespace imuwb::device
