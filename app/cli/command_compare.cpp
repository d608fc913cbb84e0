// SPDX-License-Identifier: GPL-3.0-or-later
#include <cmath>
#include <cstdio>
#include <numbers>

#include "cli_support.h"
#include "commands.h"
#include "imuwb/calib/profile_comparison.h"
#include "imuwb/io/atomic_file.h"
#include "imuwb/io/calibration_json.h"

namespace imuwb::cli {

namespace {

using Json = nlohmann::ordered_json;
constexpr double kDegPerRad = 180.0 / std::numbers::pi;

// The dip for the heading figure: the option, else a simulator's field from the reference's
// "simulation" section, else a dip fitted with either profile's magnetometer alignment, else
// 60 deg (mid-latitudes). Returns the dip and where it came from.
std::pair<double, std::string> headingDip(const Args& args, const Json& a, const Json& b) {
    if (args.value("dip-deg")) return {args.number("dip-deg", 60.0, -90.0, 90.0), "--dip-deg"};
    const Json::json_pointer field("/simulation/earth_field_ned_uT");
    if (b.contains(field) && b[field].is_array() && b[field].size() == 3) {
        const double n = b[field][0].get<double>(), d = b[field][2].get<double>();
        return {std::atan2(d, n) * kDegPerRad, "the reference's simulated earth field"};
    }
    const Json::json_pointer dip("/quality/magnetometer/alignment/dip_deg");
    for (const Json* j : {&b, &a})
        if (j->contains(dip) && (*j)[dip].is_number())
            return {(*j)[dip].get<double>(), "the fitted dip angle"};
    return {60.0, "the default (no dip known; --dip-deg sets it)"};
}

Json parseFile(const std::string& path) {
    try {
        return Json::parse(io::readWholeFile(path));
    } catch (const nlohmann::json::parse_error& e) {
        throw io::CalibrationFileError(path + ": not valid JSON: " + e.what());
    }
}

}  // namespace

// How profile A differs from profile B, the reference (profile_comparison.h).
int runCompare(const ArgList& argv) {
    const Args args(argv, {"dip-deg", "max-tilt-deg"}, {"json"});
    if (args.positional().size() != 2) throw UsageError("expected two profiles, A.json B.json");
    const std::string &path_a = args.positional()[0], &path_b = args.positional()[1];
    const calib::CalibrationProfile a = io::readCalibrationProfile(path_a);
    const calib::CalibrationProfile b = io::readCalibrationProfile(path_b);
    const auto [dip_deg, dip_source] = headingDip(args, parseFile(path_a), parseFile(path_b));
    calib::HeadingCheckOptions heading;
    heading.dip_rad = dip_deg / kDegPerRad;
    heading.max_tilt_rad = args.number("max-tilt-deg", 60.0, 0.0, 90.0) / kDegPerRad;
    const calib::ProfileComparison c = calib::compareProfiles(a, b, heading);

    const std::vector<io::ComparisonField> fields = io::comparisonFields(c);
    if (args.flag("json")) {
        Json j = io::comparisonJson(c);
        if (c.mag_heading_err_rms_deg) {
            j["heading_dip_deg"] = dip_deg;
            j["heading_max_tilt_deg"] = heading.max_tilt_rad * kDegPerRad;
        }
        std::printf("%s\n", j.dump().c_str());
        return 0;
    }
    std::printf("%s against %s (the reference)\n", path_a.c_str(), path_b.c_str());
    for (const io::ComparisonField& f : fields) std::printf("  %-58s %10.4f\n", f.label, f.value);
    if (fields.empty()) std::printf("  the two profiles have no part in common\n");
    if (c.mag_heading_err_rms_deg)
        std::printf("  (heading over tilts up to %.0f deg, dip %.1f deg from %s)\n",
                    heading.max_tilt_rad * kDegPerRad, dip_deg, dip_source.c_str());
    return 0;
}

}  // namespace imuwb::cli
