// SPDX-License-Identifier: GPL-3.0-or-later
// What a replay's refilter costs: moving the playhead back, or changing a filter, runs the
// filter bank again from the start of the file to the playhead (replay_session.h), on a
// worker thread. With the playhead at the end of each BROAD trial, the median of 5 refilters,
// with one filter and with a second one beside it: how long the call holds the GUI thread,
// and how long until the views get the result.
//   build/bin/replay_refilter [BROAD_DIR]
#include <QCoreApplication>
#include <QDir>
#include <QElapsedTimer>
#include <algorithm>
#include <cstdio>
#include <vector>

#include "imuwb/device/replay_session.h"

int main(int argc, char** argv) {
    QCoreApplication app(argc, argv);
    const QString dir = argc > 1 ? argv[1] : QString(IMUWB_SHARED_DIR) + "/datasets/broad";
    const QStringList trials = QDir(dir).entryList({"*.mat"}, QDir::Files, QDir::Name);
    if (trials.isEmpty()) {
        std::fprintf(stderr, "no BROAD trials in %s\n", qPrintable(dir));
        return 1;
    }
    std::printf(
        "| trial | samples | one filter: GUI thread, ms | until shown, ms | two filters: GUI "
        "thread, ms | until shown, ms |\n|---|---|---|---|---|---|\n");
    for (const QString& name : trials) {
        imuwb::device::ReplaySession replay;
        replay.open(dir + "/" + name);
        replay.seek(replay.endSeconds());
        auto median = [](std::vector<double> v) {
            std::sort(v.begin(), v.end());
            return v[v.size() / 2];
        };
        std::printf("| %s | %zu |", qPrintable(name), replay.session().samples.size());
        for (int filters = 1; filters <= 2; ++filters) {
            replay.filters().setFilter(1, filters == 2 ? "robust" : "");
            std::vector<double> blocked, shown;
            for (int k = 0; k < 5; ++k) {
                while (replay.busy()) QCoreApplication::processEvents();
                QElapsedTimer t;
                t.start();
                replay.refilter();
                blocked.push_back(static_cast<double>(t.nsecsElapsed()) * 1e-6);
                while (replay.busy())
                    QCoreApplication::processEvents(QEventLoop::WaitForMoreEvents);
                shown.push_back(static_cast<double>(t.nsecsElapsed()) * 1e-6);
            }
            std::printf(" %.2f | %.0f |", median(blocked), median(shown));
        }
        std::printf("\n");
    }
    return 0;
}
