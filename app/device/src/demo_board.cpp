// SPDX-License-Identifier: GPL-3.0-or-later
#include "imuwb/device/demo_board.h"

#include <sys/prctl.h>
#include <unistd.h>

#include <cmath>
#include <csignal>
#include <sstream>

namespace imuwb::device {

std::optional<DemoTimeline::Position> DemoTimeline::at(double board_s) const {
    if (!complete()) return std::nullopt;
    Position p;
    p.scenario_s = std::fmod(anchor_scenario_s + (board_s - anchor_board_s), loop_s);
    if (p.scenario_s < 0.0) p.scenario_s += loop_s;
    p.next_part = 0;
    p.to_next_s = loop_s - p.scenario_s + parts.front().begin_s;
    for (std::size_t i = 0; i < parts.size(); ++i) {
        if (parts[i].begin_s <= p.scenario_s && p.scenario_s < parts[i].end_s)
            p.part = static_cast<int>(i);
        if (parts[i].begin_s > p.scenario_s) {
            p.next_part = static_cast<int>(i);
            p.to_next_s = parts[i].begin_s - p.scenario_s;
            break;
        }
    }
    return p;
}

bool DemoTimeline::take(const std::string& line) {
    std::istringstream in(line);
    std::string word;
    in >> word;
    if (word == "scenario") {
        DemoTimeline t;
        std::string k_speed, k_loop, k_parts;
        std::size_t n = 0;
        in >> t.scenario >> k_speed >> t.speed >> k_loop >> t.loop_s >> k_parts >> n;
        if (!in || k_speed != "speed" || k_loop != "loop" || k_parts != "parts" ||
            !(t.speed > 0.0) || !(t.loop_s > 0.0))
            return false;
        *this = std::move(t);
        return true;
    }
    if (word == "part") {
        Part p;
        in >> p.scenario >> p.begin_s >> p.end_s;
        if (!in || !(p.begin_s >= 0.0 && p.end_s > p.begin_s)) return false;
        parts.push_back(std::move(p));
        return true;
    }
    if (word == "at") {
        double board = 0.0, scenario_time = 0.0;
        in >> board >> scenario_time;
        if (!in || !std::isfinite(board) || !std::isfinite(scenario_time)) return false;
        anchor_board_s = board;
        anchor_scenario_s = scenario_time;
        return true;
    }
    return false;
}

DemoBoard::DemoBoard(QObject* parent) : QObject(parent) {
    connect(&process_, &QProcess::readyReadStandardOutput, this, &DemoBoard::readOutput);
}

DemoBoard::~DemoBoard() {
    if (process_.state() == QProcess::NotRunning) return;
    process_.terminate();
    if (!process_.waitForFinished(3000)) process_.kill();
}

QString DemoBoard::start(const QString& program, const QStringList& board_args) {
    // The simulated board ends with the GUI on every exit path (SIGTERM, SIGKILL, a crash),
    // not only the orderly one of the destructor: the kernel sends it SIGTERM when the GUI goes.
    const pid_t gui = ::getpid();
    process_.setChildProcessModifier([gui] {
        ::prctl(PR_SET_PDEATHSIG, SIGTERM);
        if (::getppid() != gui) ::_exit(1);  // the GUI went before the line above
    });
    expect_reference_ = board_args.contains("--reference-device");
    process_.start(program, QStringList{"board", "--timeline"} + board_args);
    // readOutput() takes the first line as the pty's path (it runs inside waitForReadyRead).
    QElapsedTimer waited;
    waited.start();
    auto named = [this] {
        return !pty_.isEmpty() && (!expect_reference_ || !reference_pty_.isEmpty());
    };
    while (!named() && waited.elapsed() < 10000 && process_.waitForReadyRead(10000)) {
    }
    if (!named()) {
        error_ = "the simulated board did not start (" + program + ": " +
                 (process_.error() == QProcess::FailedToStart
                      ? process_.errorString()
                      : QString("no pty named; it said: ") +
                            QString::fromUtf8(process_.readAllStandardError()).trimmed()) +
                 ")";
        return {};
    }
    return pty_;
}

void DemoBoard::readOutput() {
    bool changed = false;
    while (process_.canReadLine()) {
        const std::string line = process_.readLine().trimmed().toStdString();
        if (pty_.isEmpty()) {
            pty_ = QString::fromStdString(line);
            continue;
        }
        if (expect_reference_ && reference_pty_.isEmpty() && line.rfind('/', 0) == 0) {
            reference_pty_ = QString::fromStdString(line);
            continue;
        }
        if (!timeline_.take(line)) continue;
        changed = true;
        if (line.rfind("at ", 0) == 0) since_anchor_.start();
    }
    if (changed) emit timelineChanged();
}

std::optional<DemoTimeline::Position> DemoBoard::positionNow() const {
    if (!since_anchor_.isValid()) return std::nullopt;
    return timeline_.at(timeline_.anchor_board_s +
                        static_cast<double>(since_anchor_.nsecsElapsed()) * 1e-9 * timeline_.speed);
}

void DemoBoard::skipToNextPart() {
    if (running()) ::kill(static_cast<pid_t>(process_.processId()), SIGUSR1);
}

}  // namespace imuwb::device
