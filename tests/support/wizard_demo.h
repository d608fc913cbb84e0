// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// For the wizard's tests and its accuracy bench: when the workbench-demo scenario's parts play
// (from the simulator's sequence, trajectory.h), and feeding a wizard step the way a live
// stream does, in serial-read-sized batches.

#include <vector>

#include "imuwb/imu_sample.h"
#include "imuwb/sim/trajectory.h"

namespace imuwb::wizard_demo {

struct WorkbenchDemoParts {
    double tumble_end_s, poses_begin_s, poses_end_s, still_begin_s, still_end_s;
};

inline WorkbenchDemoParts workbenchDemoParts() {
    const auto demo = sim::makeTrajectory("workbench-demo", 1);
    const sim::ScenarioPart poses = sim::scenarioPart(*demo, "six-pose");
    const sim::ScenarioPart still = sim::scenarioPart(*demo, "static");
    return {sim::scenarioPart(*demo, "tumble").end_s, poses.begin_s, poses.end_s, still.begin_s,
            still.end_s};
}

// Feeds the samples with t in [begin, end) to `step` in batches of `batch` until `stop` says
// so; returns the time reached.
template <class Step, class Stop>
double feedInBatches(const Session& session, Step& step, double begin_s, double end_s,
                     std::size_t batch, Stop stop) {
    std::vector<ImuSample> pending;
    for (const ImuSample& s : session.samples) {
        if (s.t_s < begin_s || s.t_s >= end_s) continue;
        pending.push_back(s);
        if (pending.size() < batch) continue;
        step.add(pending);
        pending.clear();
        if (stop()) return s.t_s;
    }
    step.add(pending);
    return end_s;
}

}  // namespace imuwb::wizard_demo
