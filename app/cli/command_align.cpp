// SPDX-License-Identifier: GPL-3.0-or-later
// `align BOARD REFERENCE`: the clock, mounting and heading offset between a board's recording
// and a reference device's recorded beside it (issue 16, points 3-4; calib/clock_alignment.h,
// calib/mounting_alignment.h), and the board's filter against the aligned reference.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include <nlohmann/json.hpp>

#include "cli_support.h"
#include "commands.h"
#include "imuwb/calib/board_rotation.h"
#include "imuwb/calib/mounting_alignment.h"
#include "imuwb/evaluation.h"
#include "imuwb/filter_factory.h"
#include "imuwb/io/device_alignment.h"
#include "imuwb/io/session_loader.h"
#include "imuwb/io/session_manifest.h"
#include "imuwb/orientation_error.h"

namespace imuwb::cli {

namespace {
constexpr double kDeg = 180.0 / 3.14159265358979323846;

struct AlignInputs {
    Session board, reference;
    std::string board_name, reference_name;
    std::optional<io::SessionManifest> manifest;  // a multi-device session
    std::string manifest_path;
};

AlignInputs inputs(const Args& args) {
    AlignInputs in;
    const auto& p = args.positional();
    if (p.size() == 1 && io::isMultiDeviceSession(p[0])) {
        in.manifest_path = io::manifestPath(p[0]);
        in.manifest = io::readManifest(in.manifest_path);
        const io::SessionDevice& b = in.manifest->board();
        const io::SessionDevice* r = in.manifest->referenceOf(b.name);
        if (!r)
            throw UsageError(in.manifest_path + ": no device is marked as the reference of " +
                             b.name);
        const auto folder = std::filesystem::path(in.manifest_path).parent_path();
        in.board_name = b.name;
        in.reference_name = r->name;
        in.board = io::loadSession((folder / b.csv()).string());
        in.reference = io::loadSession((folder / r->csv()).string());
        return in;
    }
    if (p.size() != 2)
        throw UsageError(
            "expected a multi-device session (a folder with manifest.json) or two recordings: "
            "BOARD REFERENCE (.csv, .raw, ...)");
    if (args.flag("store")) throw UsageError("--store needs a multi-device session");
    in.board_name = p[0];
    in.reference_name = p[1];
    in.board = loadInput(p[0]);
    in.reference = loadInput(p[1]);
    return in;
}
}  // namespace

int runAlign(const ArgList& argv) {
    const Args args(argv, {"filter"}, {"json", "store"});
    const std::string filter_name = args.value("filter", "robust");
    // "recorded": the attitude the board sent with its samples (an autopilot's, the
    // simulator's truth) instead of a filter's.
    std::unique_ptr<AttitudeFilter> filter;
    if (filter_name != "recorded") try {
            filter = makeFilter(filter_name);
        } catch (const std::invalid_argument& e) {
            throw UsageError(std::string(e.what()) + " (or recorded)");
        }
    AlignInputs in = inputs(args);
    const std::vector<Quat> estimate =
        filter ? runFilter(*filter, in.board.samples) : in.board.reference;
    if (estimate.size() != in.board.samples.size()) {
        std::fprintf(stderr, "align: %s has no recorded attitude (--filter recorded)\n",
                     in.board_name.c_str());
        return 1;
    }
    io::StoredAlignment a = io::alignDevices(
        in.board, in.reference, estimate, filter ? filter_name + " filter" : "recorded attitude");
    a.board = in.board_name;
    a.reference = in.reference_name;
    if (!a.refused.empty()) {
        std::fprintf(stderr, "align: %s and %s cannot be aligned: %s\n", in.board_name.c_str(),
                     in.reference_name.c_str(), a.refused.c_str());
        return 1;
    }
    if (in.manifest)
        a.device_clock_offset_s =
            io::deviceClockOffset(a, in.manifest->board(), *in.manifest->device(in.reference_name));
    // The board's estimate against the aligned reference at each board sample.
    const std::vector<Quat> aligned = io::alignedReferenceAtBoard(in.board, in.reference, a);
    double sum = 0.0;
    std::size_t compared = 0;
    for (std::size_t k = 0; k < aligned.size(); ++k) {
        if (isMissing(aligned[k]) || isMissing(estimate[k])) continue;
        const double e = orientationError(estimate[k], aligned[k]).total_rad * kDeg;
        sum += e * e;
        ++compared;
    }
    const double rmse_deg = compared ? std::sqrt(sum / static_cast<double>(compared)) : 0.0;
    if (compared == 0) {
        std::fprintf(stderr, "align: no board sample has an aligned reference beside it\n");
        return 1;
    }
    if (args.flag("store")) {
        io::SessionManifest m = *in.manifest;
        std::erase_if(m.alignments,
                      [&](const io::StoredAlignment& s) { return s.reference == a.reference; });
        m.alignments.push_back(a);
        io::writeManifest(m, in.manifest_path);
    }
    const EulerZyx m = eulerFromQuat(a.reference_to_board);
    const std::string spec = calib::matrixSpec(a.reference_to_board.toRotationMatrix());
    const std::string rate_source = io::referenceRateSource(in.reference);
    if (args.flag("json")) {
        nlohmann::json j;
        j["clock_offset_ms"] = 1e3 * a.clock_offset_s;
        j["clock_offset_sigma_ms"] = 1e3 * a.clock_offset_sigma_s;
        j["clock_t0_s"] = a.clock_t0_s;
        j["clock_drift_ppm"] = 1e6 * a.clock_drift;
        j["clock_drift_sigma_ppm"] = 1e6 * a.clock_drift_sigma;
        if (std::isfinite(a.device_clock_offset_s))
            j["device_clock_offset_ms"] = 1e3 * a.device_clock_offset_s;
        j["mounting_rpy_deg"] = {m.roll_rad * kDeg, m.pitch_rad * kDeg, m.yaw_rad * kDeg};
        j["mounting_sigma_deg"] = {a.mounting_sigma_rad.x() * kDeg, a.mounting_sigma_rad.y() * kDeg,
                                   a.mounting_sigma_rad.z() * kDeg};
        j["mounting_spec"] = spec;
        j["heading_offset_deg"] = a.heading_offset_rad * kDeg;
        j["heading_offset_sigma_deg"] = a.heading_offset_sigma_rad * kDeg;
        j["reference_rates_from"] = rate_source;
        j["filter"] = filter_name;
        j["rmse_against_aligned_reference_deg"] = rmse_deg;
        j["compared_samples"] = compared;
        j["stored"] = args.flag("store");
        std::printf("%s\n", j.dump(2).c_str());
        return 0;
    }
    std::printf(
        "clock: reference time = board time %+.3f ms (sigma %.3f) at board %.1f s, drift %+.1f ppm "
        "(sigma %.1f)\n",
        1e3 * a.clock_offset_s, 1e3 * a.clock_offset_sigma_s, a.clock_t0_s, 1e6 * a.clock_drift,
        1e6 * a.clock_drift_sigma);
    if (std::isfinite(a.device_clock_offset_s))
        std::printf("  between the devices' own clocks: reference = board %+.3f ms\n",
                    1e3 * a.device_clock_offset_s);
    std::printf(
        "mounting (reference axes to board axes): roll %.3f, pitch %.3f, yaw %.3f deg, sigma "
        "(%.3f, %.3f, %.3f) deg (reference rates from %s)\n  as a rotation spec: %s\n",
        m.roll_rad * kDeg, m.pitch_rad * kDeg, m.yaw_rad * kDeg, a.mounting_sigma_rad.x() * kDeg,
        a.mounting_sigma_rad.y() * kDeg, a.mounting_sigma_rad.z() * kDeg, rate_source.c_str(),
        spec.c_str());
    std::printf("heading offset between the earth frames: %.3f deg (sigma %.3f)\n",
                a.heading_offset_rad * kDeg, a.heading_offset_sigma_rad * kDeg);
    std::printf("%s against the aligned reference: RMSE %.3f deg over %zu samples\n",
                filter_name.c_str(), rmse_deg, compared);
    if (args.flag("store")) std::printf("stored in %s\n", in.manifest_path.c_str());
    return 0;
}

}  // namespace imuwb::cli
