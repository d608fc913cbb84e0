// SPDX-License-Identifier: GPL-3.0-or-later
#include "event_timing.h"

#include <QEvent>
#include <QMetaEnum>
#include <algorithm>

EventTimingApplication::EventTimingApplication(int& argc, char** argv) : QApplication(argc, argv) {
    clock_.start();
}

bool EventTimingApplication::notify(QObject* receiver, QEvent* event) {
    if (!timing_ || depth_ > 0) {
        ++depth_;
        const bool r = QApplication::notify(receiver, event);
        --depth_;
        return r;
    }
    const qint64 start = clock_.nsecsElapsed();
    const QEvent::Type type = event->type();
    ++depth_;
    const bool r = QApplication::notify(receiver, event);
    --depth_;
    const double ms = (clock_.nsecsElapsed() - start) * 1e-6;
    std::vector<SlowEvent>& slowest = start * 1e-9 < steady_from_s_ ? startup_ : steady_;
    if (slowest.size() < kKept || ms > slowest.back().ms) {
        // The receiver may be gone after its event (a deferred delete): its name is taken
        // only for events that are not deletions.
        std::string who = type == QEvent::DeferredDelete ? std::string("(deleted object)")
                                                         : receiver->metaObject()->className();
        if (type != QEvent::DeferredDelete && !receiver->objectName().isEmpty())
            who += " " + receiver->objectName().toStdString();
        const char* name = QMetaEnum::fromType<QEvent::Type>().valueToKey(type);
        slowest.push_back({ms, start * 1e-9, who, name ? name : std::to_string(int(type))});
        std::sort(slowest.begin(), slowest.end(),
                  [](const SlowEvent& a, const SlowEvent& b) { return a.ms > b.ms; });
        if (slowest.size() > kKept) slowest.pop_back();
    }
    return r;
}
