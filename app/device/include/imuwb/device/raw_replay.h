// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// A raw recording (recorder.h) decoded back into a session through the same pipeline a live
// port uses, so a replay sees what the live view saw.

#include <cstdint>
#include <functional>

#include "imuwb/device/link_pipeline.h"
#include "imuwb/device/recorder.h"

namespace imuwb::device {

// `before_record(host_ns)`, when given, runs before each record is fed (the CLI's real-time
// pacing). The session's reference column is empty when no sample carried one; its metadata
// says what corrected the readings where the stream said it (flightlog::streamCorrections).
Session decodeRawRecording(const RawRecording& raw, LinkPipeline& pipeline,
                           const std::function<void(std::int64_t)>& before_record = {});

}  // namespace imuwb::device
