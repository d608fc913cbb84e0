// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Calibration profile files (JSON, docs in README "Calibration profile"): schema id and
// version, units in the keys, every parameter as {"value": ..., "sigma": ...}, where the data
// came from, the date, and optional further sections (the fit's quality, a simulator's
// settings) kept as given.

#include <map>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "imuwb/calib/calibration_profile.h"
#include "imuwb/calib/profile_comparison.h"

namespace imuwb::io {

// A profile file that cannot be used: "<file>: <field>: <what is wrong>".
class CalibrationFileError : public std::runtime_error {
  public:
    using std::runtime_error::runtime_error;
};

inline constexpr const char* kCalibrationSchema = "imu-workbench-calibration";

nlohmann::ordered_json calibrationToJson(const calib::CalibrationProfile& profile);
std::string formatCalibrationJson(const calib::CalibrationProfile& profile);
// Parses and validates (calibration_profile.h validationError); throws CalibrationFileError.
calib::CalibrationProfile parseCalibrationJson(std::string_view text, const std::string& name);

calib::CalibrationProfile readCalibrationProfile(const std::string& path);
// Atomic (atomic_file.h); validated first. `corrected` (kLogCorrectedKey below): the sections
// fitted to a log's corrected readings, recorded in the file's quality section.
using LogCorrectedSections = std::map<std::string, std::vector<std::string>>;
void writeCalibrationProfile(const calib::CalibrationProfile& profile, const std::string& path,
                             const LogCorrectedSections& corrected = {});
void writeCalibrationJson(const nlohmann::ordered_json& json, const std::string& path);

// The figures of a profile comparison (calib/profile_comparison.h) that both profiles allow,
// each with its JSON key and its label with the unit, in a fixed order (compare, the registry).
struct ComparisonField {
    const char* key;
    const char* label;
    double value;
};
std::vector<ComparisonField> comparisonFields(const calib::ProfileComparison& comparison);
nlohmann::ordered_json comparisonJson(const calib::ProfileComparison& comparison);

// One quality gate a profile file records: "quality": {"magnetometer": {"passed": false,
// "verdict": "fail: gaps 30.88 >= 15"}, ...} (calibrate writes them; parseCalibrationJson keeps
// no quality, so they are read apart).
struct QualityGate {
    std::string section;
    bool passed = true;
    std::string verdict;
};
// The gates of a "quality" section, in its order; none when it has none.
std::vector<QualityGate> qualityGates(const nlohmann::json& quality);
// The "quality" section of the profile file at `path` (null when it has none); throws
// CalibrationFileError when the file is not JSON.
nlohmann::json readQualitySection(const std::string& path);
// The gates of the profile file at `path`; throws CalibrationFileError when it is not JSON.
std::vector<QualityGate> readQualityGates(const std::string& path);
// "magnetometer (fail: gaps 30.88 >= 15)" for each failed gate, joined by "; "; empty when none
// failed.
std::string failedGates(const std::vector<QualityGate>& gates);

// "quality": {"fitted_on_corrected_log": {"magnetometer": ["COMPASS_OFS_X=12", ...], ...}}:
// the sections calibrate fitted to readings the board's stored calibration had already
// corrected (a flight log's, an autopilot's stream), with the parameters that had
// (flightlog::logCorrections). Such a fit is a residual: applied to that log's readings it is
// right, written as the board's calibration it would replace the stored one.
inline constexpr const char* kLogCorrectedKey = "fitted_on_corrected_log";
// LogCorrectedSections: section -> the parameters, as kLogCorrectedKey holds them.
// The sections of a "quality" section's kLogCorrectedKey, each with its parameters; empty when
// it has none.
LogCorrectedSections logCorrectedSections(const nlohmann::json& quality);
// Why `profile` must not be written to a board or exported as its calibration: the first of
// its sections that `corrected` names, with the parameters and what to do instead; empty when
// none. `magnetometer_only`: only the magnetometer section is written (MotionCal's packet).
std::string logResidualRefusal(const LogCorrectedSections& corrected,
                               const calib::CalibrationProfile& profile,
                               bool magnetometer_only = false);
// The profile's JSON with `corrected` recorded in its quality section (none: calibrationToJson).
nlohmann::ordered_json calibrationToJson(const calib::CalibrationProfile& profile,
                                         const LogCorrectedSections& corrected);

// The current UTC time as ISO 8601, for created_utc.
std::string utcNowIso8601();

}  // namespace imuwb::io
