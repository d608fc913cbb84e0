// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// For --measure (docs/gui.md): a QApplication that times every event the GUI thread delivers
// from its event loop (not the ones sent from inside another event, nor other threads') and keeps
// the slowest, with the receiver's class and name and the event's type, so that a GUI-thread stall
// can be traced to what caused it. Start-up (the OpenGL context, VTK's shaders, the first layout)
// is kept apart from the steady state.

#include <QApplication>
#include <QElapsedTimer>
#include <string>
#include <vector>

struct SlowEvent {
    double ms = 0.0;
    double at_s = 0.0;  // since the application started
    std::string receiver, event;
};

class EventTimingApplication : public QApplication {
  public:
    EventTimingApplication(int& argc, char** argv);
    bool notify(QObject* receiver, QEvent* event) override;
    // Events before `steady_from_s` count as start-up.
    void setTiming(bool on, double steady_from_s) {
        timing_ = on;
        steady_from_s_ = steady_from_s;
    }
    // The slowest events, slowest first.
    const std::vector<SlowEvent>& slowestAtStartup() const { return startup_; }
    const std::vector<SlowEvent>& slowest() const { return steady_; }
    // How many events were timed in each phase (the report's check that timing ran).
    long timedAtStartup() const { return timed_at_startup_; }
    long timedSteady() const { return timed_steady_; }
    static constexpr std::size_t kKept = 12;

  private:
    QElapsedTimer clock_;
    bool timing_ = false;
    int depth_ = 0;
    double steady_from_s_ = 0.0;
    std::vector<SlowEvent> startup_, steady_;
    long timed_at_startup_ = 0, timed_steady_ = 0;
};
