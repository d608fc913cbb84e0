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
    // The receiver may be gone after its event: a deferred delete, or a single-shot timer,
    // which deletes itself in its timer event. So its names are taken before (the class name
    // is the meta-object's static string; the object name is implicitly shared, no copy).
    const char* receiver_class = receiver->metaObject()->className();
    const QString receiver_name = receiver->objectName();
    const qint64 start = clock_.nsecsElapsed();
    const QEvent::Type type = event->type();
    ++depth_;
    const bool r = QApplication::notify(receiver, event);
    --depth_;
    const double ms = (clock_.nsecsElapsed() - start) * 1e-6;
    std::vector<SlowEvent>& slowest = start * 1e-9 < steady_from_s_ ? startup_ : steady_;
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
