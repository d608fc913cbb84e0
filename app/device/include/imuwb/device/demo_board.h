// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// The demo's simulated board (imu-workbench-cli board --timeline) as a child of the GUI: it
// ends with the GUI on every exit path (PR_SET_PDEATHSIG), and its stdout tells what part of
// the scenario plays when (docs/protocol.md, "Simulated board"), so that the wizard can say
// what the board is doing now, when the next part starts, and skip to it (SIGUSR1).

#include <QElapsedTimer>
#include <QObject>
#include <QProcess>
#include <optional>
#include <string>
#include <vector>

namespace imuwb::device {

// What the board announced: its scenario's parts on a loop, and anchors tying its clock to
// the scenario's (the latest one counts; a skip moves the scenario, not the clock).
struct DemoTimeline {
    struct Part {
        std::string scenario;
        double begin_s = 0.0, end_s = 0.0;  // scenario time
    };
    std::string scenario;
    double speed = 1.0;   // scenario seconds per wall-clock second
    double loop_s = 0.0;  // the scenario's length; it plays again from 0
    std::vector<Part> parts;
    double anchor_board_s = 0.0, anchor_scenario_s = 0.0;
    bool complete() const { return loop_s > 0.0 && !parts.empty(); }

    struct Position {
        double scenario_s = 0.0;
        int part = -1;           // the part playing, -1 in a turn between parts
        int next_part = 0;       // the one that starts next (wraps to the first)
        double to_next_s = 0.0;  // board (= scenario) seconds until it starts
    };
    // Where the scenario is at the board's time `board_s`; nullopt before the parts are known.
    std::optional<Position> at(double board_s) const;
    // Reads one line of the board's stdout into the timeline; false for a line that is not
    // part of it (the pty's path), with nothing changed.
    bool take(const std::string& line);
};

// The simulated board's ranges (imu-workbench-cli board --rate, --speed), which the GUI's
// --rate and --board-speed pass on.
inline constexpr double kBoardMinRate_hz = 1.0, kBoardMaxRate_hz = 1000.0;
inline constexpr double kBoardMinSpeed = 0.01, kBoardMaxSpeed = 100.0;

class DemoBoard : public QObject {
    Q_OBJECT
  public:
    explicit DemoBoard(QObject* parent = nullptr);
    ~DemoBoard() override;
    // Starts `program` (imu-workbench-cli) as `board --timeline ARGS` and waits for its pty;
    // "" when it did not start (the reason in error()).
    QString start(const QString& program, const QStringList& board_args);
    const QString& error() const { return error_; }
    // The board's pseudo-terminal; "" before it started.
    const QString& pty() const { return pty_; }
    // With --reference-device in the arguments: the reference's pty (the second line), else "".
    const QString& referencePty() const { return reference_pty_; }
    const DemoTimeline& timeline() const { return timeline_; }
    // Where the scenario is now: the last anchor plus the wall-clock time since it arrived,
    // times the speed (the board announces an anchor as it sends its sample).
    std::optional<DemoTimeline::Position> positionNow() const;
    // Asks the board to jump to the next part (it announces where it went).
    void skipToNextPart();
    bool running() const { return process_.state() == QProcess::Running; }

  signals:
    void timelineChanged();

  private:
    void readOutput();
    QProcess process_;
    DemoTimeline timeline_;
    bool expect_reference_ = false;
    QString reference_pty_;
    QString error_;
    QString pty_;  // the first line of its stdout
    QElapsedTimer since_anchor_;
};

}  // namespace imuwb::device
