// SPDX-License-Identifier: GPL-3.0-or-later
#include "imuwb/device/raw_replay.h"

#include "imuwb/flightlog/flight_log_session.h"

namespace imuwb::device {

Session decodeRawRecording(const RawRecording& raw, LinkPipeline& pipeline,
                           const std::function<void(std::int64_t)>& before_record) {
    Session session;
    std::vector<StampedSample> decoded;
    bool any_reference = false;
    auto take = [&] {
        for (const auto& s : decoded) {
            session.samples.push_back(s.sample);
            session.reference.push_back(s.reference ? *s.reference : missingAttitude());
            session.host_time_s.push_back(s.host_s);
            any_reference = any_reference || s.reference.has_value();
        }
        decoded.clear();
    };
    for (const RawRecord& r : raw.records) {
        if (before_record) before_record(r.host_ns);
        pipeline.feed(r.host_ns, r.bytes, decoded);
        take();
    }
    pipeline.finish(decoded);  // what the decoder held for the reference after it
    take();
    if (!any_reference) session.reference.clear();
    // What the stream said corrected its readings (an autopilot's HEARTBEAT), as a recording's
    // CSV says it.
    session.metadata = flightlog::streamCorrections(pipeline.readingsCorrectedBy());
    return session;
}

}  // namespace imuwb::device
