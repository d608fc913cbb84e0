// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Argument parsing and report printing shared by the CLI's subcommands.

#include <map>
#include <memory>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "imuwb/calib/calibration_profile.h"
#include "imuwb/evaluation.h"

namespace imuwb::cli {

// Wrong usage: printed with the subcommand's usage, exit code 2.
class UsageError : public std::runtime_error {
  public:
    using std::runtime_error::runtime_error;
};

// `--name value`, `--name=value`, `-x value` and `--flag`; everything else is positional.
class Args {
  public:
    Args(const std::vector<std::string>& argv, const std::set<std::string>& value_options,
         const std::set<std::string>& flag_options);

    std::optional<std::string> value(const std::string& name) const;
    std::string value(const std::string& name, const std::string& fallback) const;
    // Every value of an option that may be given more than once (record's --port), in order;
    // value() gives the last.
    std::vector<std::string> values(const std::string& name) const;
    // Refuses what is not a finite number; with a range, what lies outside it (naming both).
    double number(const std::string& name, double fallback) const;
    double number(const std::string& name, double fallback, double min, double max) const;
    long integer(const std::string& name, long fallback) const;
    long integer(const std::string& name, long fallback, long min, long max) const;
    bool flag(const std::string& name) const { return flags_.count(name) > 0; }
    // -o / --output; refused (std::runtime_error) when it is the same file as one of `inputs`.
    std::optional<std::string> output(const std::vector<std::string>& inputs = {}) const;
    const std::vector<std::string>& positional() const { return positional_; }
    // The single positional argument; UsageError if there is not exactly one.
    const std::string& onePositional(const char* what) const;

  private:
    template <class T>
    T parsedValue(const std::string& name, T fallback, const char* what) const;

    std::map<std::string, std::string> values_;
    std::map<std::string, std::vector<std::string>> all_values_;
    std::set<std::string> flags_;
    std::vector<std::string> positional_;
};

// A session file as the commands read it (io::loadSession), saying on stderr when the file is
// damaged (a flight log cut short by a brownout): what could be read is used, and the user is
// told that it is not the whole file.
Session loadInput(const std::string& path);

// A profile whose recorded quality gates failed (calibrate's exit 3) does not leave the
// workbench for a board unless `--accept-failed` is given: throws std::runtime_error naming the
// file and the gates. With the flag it says so on stderr and returns the gates' text for the
// output's own header; "" for a profile that failed nothing. `sections`: the quality sections
// the output carries ("magnetometer" for MotionCal's packet); empty: all of them.
std::string refuseFailedProfile(const Args& args, const std::string& profile_path,
                                const std::vector<std::string>& sections = {});

// Throws std::runtime_error (naming the parameters) when a section the output carries (the
// magnetometer alone with `magnetometer_only`: MotionCal's packet) was fitted to readings the
// board's stored calibration had already corrected (a flight log's, an autopilot's stream)
// (calibration_json.h, kLogCorrectedKey): it is a residual on top of that calibration, and written
// to the board it would replace it. No flag takes it.
void refuseLogResidual(const std::string& profile_path, const calib::CalibrationProfile& profile,
                       bool magnetometer_only = false);

// A stored parameter's value as text in its own type (flightlog::StoredParameter): an integer
// whole (PX4's int32 device ids: %g printed 1310988 as 1.31099e+06), a float as %.6g with a
// decimal point (a float scale of 1 reads "1.0", not as an integer).
std::string parameterText(double value, bool integer);

// "a, b, c".
std::string commaSeparated(const std::vector<std::string>& names);

struct Command {
    const char* name;
    const char* summary;
    const char* usage;
    int (*run)(const std::vector<std::string>& args);
    std::string (*details)() = nullptr;  // more lines for --help (a list that lives elsewhere)
};

// With `--board-rotation SPEC` (board_rotation.h), or else `profile_rotation` (the profile's):
// turns every sample from the sensor's axes into the body's, once. A session that was recorded
// with a rotation applied says so in its metadata ("board_rotation") and is not turned again;
// a rotation that contradicts the profile's or the session's is refused (UsageError).
calib::BoardRotation applyBoardRotation(const Args& args, Session& session,
                                        const calib::BoardRotation& profile_rotation);

struct CalibrationOption {
    std::string report;  // a line for the report, "" without --calibration
    // With --gyro-noise-from-profile: the profile's gyro noise model for the EKF.
    std::optional<calib::GyroNoiseCalibration> gyro_noise;
};

// A filter by name with, for an EKF, the profile's gyro noise model (ekf_gyro_noise.h) and
// then `--set name=value[,name=value...]` applied (ekf_parameters.h); UsageError for an
// unknown filter or parameter, or --set for a filter that is no EKF (the gyro integrator
// ignores the noise model).
std::unique_ptr<AttitudeFilter> makeConfiguredFilter(
    const std::string& name, const std::optional<std::string>& sets,
    const std::optional<calib::GyroNoiseCalibration>& gyro_noise = std::nullopt);

// With `--calibration FILE.json`: the profile corrects every sample before a filter sees it;
// with `--gyro-noise-from-profile` as well, its noise model is taken (UsageError without one).
// A profile that failed its quality gate is applied, with a warning on stderr.
CalibrationOption applyCalibrationOption(const Args& args, Session& session);

// The evaluation report, human-readable or as one JSON object (keys in docs/cli.md).
std::string formatEvaluation(const EvaluationResult& r);
// `magnetometer`: "present" or "absent" (6D), or nullptr to leave the key out.
std::string evaluationJson(const EvaluationResult& r, const char* magnetometer = nullptr);
// A one-line-per-filter comparison table.
std::string formatComparisonTable(const std::vector<EvaluationResult>& results);

}  // namespace imuwb::cli
