// SPDX-License-Identifier: GPL-3.0-or-later
// --measure's event timing (app/gui/event_timing.h) is the GUI thread's. Qt calls notify() in
// the receiver's thread, and the serial link's port lives in a thread of its own: its events
// went through the same nesting depth and the same lists, unguarded. While one of them was being
// delivered the GUI thread's events were taken as nested and not timed, and a lost update of the
// depth could leave it raised for good. Measured before: test_main_window's demo reported no
// steady-state event three times in loaded runs (81 frames drawn, `events_timed.steady` 0).
#include <QEvent>
#include <QScopeGuard>
#include <QSemaphore>
#include <QThread>
#include <QtTest>

#include "event_timing.h"

namespace {

// An object whose custom events stay in delivery until `release` is given.
class Blocking : public QObject {
  public:
    QSemaphore entered, release;
    bool event(QEvent* e) override {
        if (e->type() != QEvent::User) return QObject::event(e);
        entered.release();
        release.acquire();
        return true;
    }
};

class Counting : public QObject {
  public:
    int delivered = 0;
    bool event(QEvent* e) override {
        if (e->type() != QEvent::User) return QObject::event(e);
        ++delivered;
        return true;
    }
};

// Whether `events` hold `receiver`'s User event (moveToThread sends it a ThreadChange of its own,
// in the calling thread).
bool holds(const std::vector<SlowEvent>& events, const std::string& receiver) {
    return std::any_of(events.begin(), events.end(), [&](const SlowEvent& e) {
        return e.receiver.find(receiver) != std::string::npos && e.event == "User";
    });
}

}  // namespace

class TestEventTiming : public QObject {
    Q_OBJECT
  private slots:
    void theGuiThreadIsTimedWhileAnotherThreadDeliversAnEvent() {
        auto* app = static_cast<EventTimingApplication*>(QCoreApplication::instance());
        app->setTiming(true, 0.0);
        QThread worker;
        Blocking blocking;
        blocking.setObjectName("worker-object");
        blocking.moveToThread(&worker);
        worker.start();
        // Whatever fails below, the worker is let go and joined (~QThread aborts on a running one).
        auto release = qScopeGuard([&] {
            blocking.release.release();
            worker.quit();
            worker.wait(5000);
        });
        QCoreApplication::postEvent(&blocking, new QEvent(QEvent::User));
        QVERIFY(blocking.entered.tryAcquire(1, 5000));  // the worker is inside notify()
        Counting gui;
        gui.setObjectName("gui-object");
        const long timed_before = app->timedSteady();
        QCoreApplication::postEvent(&gui, new QEvent(QEvent::User));
        QCoreApplication::sendPostedEvents(&gui, QEvent::User);
        QCOMPARE(gui.delivered, 1);
        release.dismiss();
        blocking.release.release();
        worker.quit();
        QVERIFY(worker.wait(5000));
        QCOMPARE(app->timedSteady(), timed_before + 1);
        QVERIFY(holds(app->slowest(), "gui-object"));
        QVERIFY2(!holds(app->slowest(), "worker-object"), "another thread's event was timed");
        app->setTiming(false, 0.0);
    }
};

int main(int argc, char** argv) {
    if (qEnvironmentVariableIsEmpty("DISPLAY")) qputenv("QT_QPA_PLATFORM", "offscreen");
    EventTimingApplication app(argc, argv);
    TestEventTiming test;
    return QTest::qExec(&test, argc, argv);
}

#include "test_event_timing.moc"
