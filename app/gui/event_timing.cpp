// SPDX-License-Identifier: GPL-3.0-or-later
#include "event_timing.h"

#include <QEvent>
#include <QMetaEnum>
#include <QThread>
#include <algorithm>

EventTimingApplication::EventTimingApplication(int& argc, char** argv) : QApplication(argc, argv) {
    clock_.start();
}

namespace {
// The nesting depth, restored however the event ends: an exception thrown in a nested event and
// caught by the outer one's handler would otherwise leave it raised, and no later event would
// be timed.
struct DepthGuard {
    explicit DepthGuard(int& depth) : depth_(depth) { ++depth_; }
    ~DepthGuard() { --depth_; }
    DepthGuard(const DepthGuard&) = delete;
    DepthGuard& operator=(const DepthGuard&) = delete;
    int& depth_;
};
}  // namespace

bool EventTimingApplication::notify(QObject* receiver, QEvent* event) {
    // Qt calls notify() in the receiver's thread (the serial link's port has one of its own):
    // those events are not the GUI thread's, and the depth and the lists are the GUI thread's
    // alone (shared, a worker's event hid the GUI's from the timing, and a lost update of the
    // depth could stop it for good: test_event_timing).
    if (QThread::currentThread() != thread()) return QApplication::notify(receiver, event);
    if (!timing_ || depth_ > 0) {
        const DepthGuard nested(depth_);
        return QApplication::notify(receiver, event);
    }
    // The receiver may be gone after its event: a deferred delete, or a single-shot timer,
    // which deletes itself in its timer event. So its names are taken before (the class name
    // is the meta-object's static string; the object name is implicitly shared, no copy).
    const char* receiver_class = receiver->metaObject()->className();
    const QString receiver_name = receiver->objectName();
    const qint64 start = clock_.nsecsElapsed();
    const QEvent::Type type = event->type();
    bool r = false;
    {
        const DepthGuard outer(depth_);
        r = QApplication::notify(receiver, event);
    }
    const double ms = (clock_.nsecsElapsed() - start) * 1e-6;
    const bool at_startup = start * 1e-9 < steady_from_s_;
    ++(at_startup ? timed_at_startup_ : timed_steady_);
    std::vector<SlowEvent>& slowest = at_startup ? startup_ : steady_;
    if (slowest.size() < kKept || ms > slowest.back().ms) {
        std::string who = receiver_class;
        if (!receiver_name.isEmpty()) who += " " + receiver_name.toStdString();
        const char* name = QMetaEnum::fromType<QEvent::Type>().valueToKey(type);
        slowest.push_back({ms, start * 1e-9, who, name ? name : std::to_string(int(type))});
        std::sort(slowest.begin(), slowest.end(),
                  [](const SlowEvent& a, const SlowEvent& b) { return a.ms > b.ms; });
        if (slowest.size() > kKept) slowest.pop_back();
    }
    return r;
}
