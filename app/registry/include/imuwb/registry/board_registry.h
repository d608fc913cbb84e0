// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// The board registry (issue 16, point 7): every board a bench has calibrated, by its identity,
// and every profile saved for it with its date, the bench, its quality figures, pass/fail and
// how it differs from the board's previous profile (calib/profile_comparison.h: drift of the
// hard iron, the biases, the scales). One SQLite file by default (Qt SQL, QSQLITE, in WAL mode
// so that readers do not block the writer); for a factory with several benches the same tables
// on a PostgreSQL server (QPSQL).
//
// Concurrent writers lose nothing: each profile is one transaction that takes the write lock
// before it reads the board's previous profile (SQLite: BEGIN IMMEDIATE, waiting up to 30 s for
// another bench; PostgreSQL: the board's row locked FOR UPDATE), so two benches saving the same
// board both land, each compared with the one before it.

#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "imuwb/calib/calibration_profile.h"
#include "imuwb/io/board_id.h"

namespace imuwb::registry {

class RegistryError : public std::runtime_error {
  public:
    using std::runtime_error::runtime_error;
};

// Where the registry is: a file path or sqlite:PATH, or postgresql://USER[:PASSWORD]@HOST[:PORT]/DB
// (port 1..65535, default 5432). parse() refuses anything else, naming it.
struct RegistryLocation {
    bool postgresql = false;
    std::string path;  // SQLite
    std::string user, password, host, database;
    int port = 5432;
    static RegistryLocation parse(const std::string& text);
    // The default: boards.sqlite in the user's application data folder.
    static RegistryLocation defaultLocation();
    std::string describe() const;  // without the password
};

using io::boardIdError;

struct ProfileRecord {
    long long id = 0;
    std::string board_id, saved_utc, bench;
    std::optional<bool> passed;  // all the quality gates the profile has; none: no gate
    std::string quality_json;    // the profile's "quality" section
    std::string profile_json;    // the profile as saved
    std::string drift_json;      // against the board's previous profile; "" for the first
};

struct BoardSummary {
    std::string id, first_seen_utc, last_saved_utc;
    long long profiles = 0;
    std::optional<bool> last_passed;
};

class BoardRegistry {
  public:
    // Opens (creating the tables where missing); throws RegistryError with the reason.
    explicit BoardRegistry(const RegistryLocation& location);
    ~BoardRegistry();
    BoardRegistry(const BoardRegistry&) = delete;
    BoardRegistry& operator=(const BoardRegistry&) = delete;

    // `profile_json`: the profile's file as written (calibration_json.h); the board id is
    // `board_id`, refused (RegistryError) outside boardIdError's range, and so is a profile
    // with a residual fitted to corrected readings (io::logResidualRefusal). Returns what was
    // stored.
    ProfileRecord add(const std::string& board_id, const std::string& profile_json,
                      const std::string& bench);
    std::vector<BoardSummary> boards();
    std::optional<BoardSummary> board(const std::string& id);
    std::vector<ProfileRecord> history(const std::string& id);  // oldest first

  private:
    void exec(const std::string& sql);
    std::string connection_;
    bool postgresql_ = false;
};

}  // namespace imuwb::registry
