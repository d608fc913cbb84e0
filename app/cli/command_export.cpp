// SPDX-License-Identifier: GPL-3.0-or-later
#include <cstdio>
#include <filesystem>

#include "cli_support.h"
#include "commands.h"
#include "imuwb/io/atomic_file.h"
#include "imuwb/io/calibration_exports.h"
#include "imuwb/io/calibration_json.h"

namespace imuwb::cli {

// A profile as a firmware header, ArduPilot parameters or MotionCal's packet
// (calibration_exports.h).
int runExport(const ArgList& argv) {
    const Args args(argv, {"o", "output", "format"}, {"accept-failed"});
    const std::string& input = args.onePositional("PROFILE.json");
    const auto out = args.output({input});
    if (!out) throw UsageError("missing -o FILE");
    const std::string format = args.value("format", "");
    if (format != "c-header" && format != "ardupilot" && format != "px4" && format != "motioncal")
        throw UsageError("--format must be c-header, ardupilot, px4 or motioncal");
    const calib::CalibrationProfile profile = io::readCalibrationProfile(input);
    refuseLogResidual(input, profile, format == "motioncal");
    // MotionCal's packet carries the magnetometer only: only its gate counts there.
    const std::string failed = format == "motioncal"
                                   ? refuseFailedProfile(args, input, {"magnetometer"})
                                   : refuseFailedProfile(args, input);
    const std::string stem = std::filesystem::path(*out).stem().string();
    if (format == "c-header") {
        io::writeFileAtomically(
            *out, io::failedGateNote(failed, true) + io::firmwareHeader(profile, stem));
    } else if (format == "ardupilot" || format == "px4") {
        const std::string parameters = format == "px4" ? io::px4Parameters(profile, input)
                                                       : io::ardupilotParameters(profile, input);
        io::writeFileAtomically(*out, io::failedGateNote(failed, false) + parameters);
        // What the target cannot hold is said where the user looks, not only in the file.
        constexpr std::string_view kNotExported = "# not exported: ";
        std::size_t at = 0;
        while ((at = parameters.find(kNotExported, at)) != std::string::npos) {
            const std::size_t end = parameters.find('\n', at);
            std::printf("note: %s\n", parameters.substr(at + 2, end - at - 2).c_str());
            at = end;
        }
    } else {
        const auto packet = io::motionCalPacket(profile);
        io::writeFileAtomically(
            *out, std::string_view(reinterpret_cast<const char*>(packet.data()), packet.size()));
        std::printf("MotionCal packet (%zu bytes):", packet.size());
        for (const std::uint8_t b : packet) std::printf(" %02x", b);
        std::printf("\n");
        if (profile.magnetometer && profile.magnetometer->alignment_rad.norm() > 0.0)
            std::printf(
                "note: the magnetometer's alignment to the accelerometer is not in the "
                "packet (MotionCal's matrix is symmetric)\n");
    }
    std::printf("wrote %s\n", out->c_str());
    return 0;
}

}  // namespace imuwb::cli
