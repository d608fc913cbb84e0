// SPDX-License-Identifier: GPL-3.0-or-later
#include "imuwb/registry/board_registry.h"

#include <QDir>
#include <QFileInfo>
#include <QSqlDatabase>
#include <QSqlError>
#include <QSqlQuery>
#include <QStandardPaths>
#include <QVariant>
#include <atomic>
#include <regex>

#include <nlohmann/json.hpp>

#include "imuwb/calib/profile_comparison.h"
#include "imuwb/io/calibration_json.h"

namespace imuwb::registry {

namespace {

std::atomic<int> g_connections{0};

QSqlDatabase database(const std::string& connection) {
    return QSqlDatabase::database(QString::fromStdString(connection), false);
}

[[noreturn]] void fail(const std::string& what, const QSqlError& e) {
    throw RegistryError(what + ": " + e.text().toStdString());
}

QSqlQuery prepared(const std::string& connection, const char* sql) {
    QSqlQuery q(database(connection));
    if (!q.prepare(sql)) fail(std::string("registry: cannot prepare ") + sql, q.lastError());
    return q;
}

void run(QSqlQuery& q, const char* what) {
    if (!q.exec()) fail(std::string("registry: ") + what, q.lastError());
}

// All the quality gates of the profile's "quality" section passed; none when it has none.
std::optional<bool> passedFromQuality(const nlohmann::json& quality) {
    const std::vector<io::QualityGate> gates = io::qualityGates(quality);
    if (gates.empty()) return std::nullopt;
    return io::failedGates(gates).empty();
}

std::optional<bool> boolOrNull(const QVariant& v) {
    if (v.isNull()) return std::nullopt;
    return v.toInt() != 0;
}

ProfileRecord record(const QSqlQuery& q) {
    ProfileRecord r;
    r.id = q.value(0).toLongLong();
    r.board_id = q.value(1).toString().toStdString();
    r.saved_utc = q.value(2).toString().toStdString();
    r.bench = q.value(3).toString().toStdString();
    r.passed = boolOrNull(q.value(4));
    r.quality_json = q.value(5).toString().toStdString();
    r.profile_json = q.value(6).toString().toStdString();
    r.drift_json = q.value(7).toString().toStdString();
    return r;
}

constexpr const char* kRecordColumns =
    "id, board_id, saved_utc, bench, passed, quality_json, profile_json, drift_json";

}  // namespace

RegistryLocation RegistryLocation::parse(const std::string& text) {
    RegistryLocation l;
    if (text.rfind("postgresql://", 0) == 0 || text.rfind("postgres://", 0) == 0) {
        static const std::regex url(
            R"(postgres(?:ql)?://([^:@/]+)(?::([^@/]*))?@([^:/]+)(?::(\d{1,5}))?/([A-Za-z0-9_\-]+))");
        std::smatch m;
        if (!std::regex_match(text, m, url))
            throw RegistryError("--registry " + text +
                                ": not postgresql://USER[:PASSWORD]@HOST[:PORT]/DATABASE");
        l.postgresql = true;
        l.user = m[1];
        l.password = m[2];
        l.host = m[3];
        l.database = m[5];
        if (m[4].matched) {
            l.port = std::stoi(m[4]);
            if (l.port < 1 || l.port > 65535)
                throw RegistryError("--registry: port " + std::string(m[4]) +
                                    " is outside 1..65535");
        }
        return l;
    }
    l.path = text.rfind("sqlite:", 0) == 0 ? text.substr(7) : text;
    if (l.path.empty()) throw RegistryError("--registry: an empty path");
    return l;
}

RegistryLocation RegistryLocation::defaultLocation() {
    const QString folder = QStandardPaths::writableLocation(QStandardPaths::AppDataLocation);
    RegistryLocation l;
    l.path = QDir(folder.isEmpty() ? QDir::homePath() + "/.local/share/imu-workbench" : folder)
                 .filePath("boards.sqlite")
                 .toStdString();
    return l;
}

std::string RegistryLocation::describe() const {
    if (!postgresql) return "sqlite:" + path;
    return "postgresql://" + user + "@" + host + ":" + std::to_string(port) + "/" + database;
}

BoardRegistry::BoardRegistry(const RegistryLocation& l) : postgresql_(l.postgresql) {
    connection_ = "imuwb-registry-" + std::to_string(g_connections++);
    QSqlDatabase db = QSqlDatabase::addDatabase(postgresql_ ? "QPSQL" : "QSQLITE",
                                                QString::fromStdString(connection_));
    if (!db.isValid())
        throw RegistryError(
            std::string("registry: the Qt SQL driver ") +
            (postgresql_ ? "QPSQL (libqt6sql6-psql)" : "QSQLITE (libqt6sql6-sqlite)") +
            " is not installed");
    if (postgresql_) {
        db.setHostName(QString::fromStdString(l.host));
        db.setPort(l.port);
        db.setUserName(QString::fromStdString(l.user));
        db.setPassword(QString::fromStdString(l.password));
        db.setDatabaseName(QString::fromStdString(l.database));
    } else {
        const QString path = QString::fromStdString(l.path);
        QDir().mkpath(QFileInfo(path).absolutePath());
        db.setDatabaseName(path);
        db.setConnectOptions("QSQLITE_BUSY_TIMEOUT=30000");
    }
    if (!db.open()) fail("registry: cannot open " + l.describe(), db.lastError());
    if (!postgresql_) {
        exec("PRAGMA journal_mode=WAL");
        exec("PRAGMA foreign_keys=ON");
    }
    exec("CREATE TABLE IF NOT EXISTS boards (id TEXT PRIMARY KEY, first_seen_utc TEXT NOT NULL)");
    exec(std::string("CREATE TABLE IF NOT EXISTS profiles (id ") +
         (postgresql_ ? "BIGSERIAL PRIMARY KEY" : "INTEGER PRIMARY KEY AUTOINCREMENT") +
         ", board_id TEXT NOT NULL REFERENCES boards(id), saved_utc TEXT NOT NULL, bench TEXT "
         "NOT NULL, passed INTEGER, quality_json TEXT NOT NULL, profile_json TEXT NOT NULL, "
         "drift_json TEXT NOT NULL)");
    exec("CREATE INDEX IF NOT EXISTS profiles_by_board ON profiles (board_id, id)");
}

BoardRegistry::~BoardRegistry() {
    {
        QSqlDatabase db = database(connection_);
        if (db.isOpen()) db.close();
    }
    QSqlDatabase::removeDatabase(QString::fromStdString(connection_));
}

void BoardRegistry::exec(const std::string& sql) {
    QSqlQuery q(database(connection_));
    if (!q.exec(QString::fromStdString(sql))) fail("registry: " + sql, q.lastError());
}

ProfileRecord BoardRegistry::add(const std::string& board_id, const std::string& profile_json,
                                 const std::string& bench) {
    if (const auto why = boardIdError(board_id)) throw RegistryError("registry: " + *why);
    // The profile is checked whole before anything is written.
    const calib::CalibrationProfile profile =
        io::parseCalibrationJson(profile_json, "the profile for " + board_id);
    const nlohmann::json j = nlohmann::json::parse(profile_json);
    // The registry holds a board's calibrations, and the drift compares each with the one
    // before: a residual fitted to corrected readings (a flight log's, an autopilot's stream)
    // is neither.
    if (const std::string why = io::logResidualRefusal(
            io::logCorrectedSections(j.contains("quality") ? j["quality"] : nlohmann::json()),
            profile);
        !why.empty())
        throw RegistryError("registry: the profile for " + board_id +
                            " is not the board's calibration: " + why);
    ProfileRecord r;
    r.board_id = board_id;
    r.saved_utc = io::utcNowIso8601();
    r.bench = bench;
    r.quality_json = j.contains("quality") ? j["quality"].dump() : "{}";
    r.passed = passedFromQuality(j.contains("quality") ? j["quality"] : nlohmann::json());
    r.profile_json = profile_json;
    exec(postgresql_ ? "BEGIN" : "BEGIN IMMEDIATE");
    try {
        QSqlQuery board = prepared(
            connection_,
            "INSERT INTO boards (id, first_seen_utc) VALUES (?, ?) ON CONFLICT (id) DO NOTHING");
        board.addBindValue(QString::fromStdString(board_id));
        board.addBindValue(QString::fromStdString(r.saved_utc));
        run(board, "insert the board");
        if (postgresql_) {
            QSqlQuery lock = prepared(connection_, "SELECT id FROM boards WHERE id = ? FOR UPDATE");
            lock.addBindValue(QString::fromStdString(board_id));
            run(lock, "lock the board");
        }
        QSqlQuery last = prepared(connection_,
                                  "SELECT profile_json FROM profiles WHERE board_id = ? ORDER BY "
                                  "id DESC LIMIT 1");
        last.addBindValue(QString::fromStdString(board_id));
        run(last, "read the board's last profile");
        if (last.next()) {
            const calib::CalibrationProfile previous = io::parseCalibrationJson(
                last.value(0).toString().toStdString(), "the last profile of " + board_id);
            r.drift_json = io::comparisonJson(calib::compareProfiles(profile, previous)).dump();
        }
        QSqlQuery insert = prepared(connection_,
                                    "INSERT INTO profiles (board_id, saved_utc, bench, passed, "
                                    "quality_json, profile_json, drift_json) VALUES (?, ?, ?, ?, "
                                    "?, ?, ?)");
        insert.addBindValue(QString::fromStdString(board_id));
        insert.addBindValue(QString::fromStdString(r.saved_utc));
        insert.addBindValue(QString::fromStdString(bench));
        insert.addBindValue(r.passed ? QVariant(*r.passed ? 1 : 0) : QVariant());
        insert.addBindValue(QString::fromStdString(r.quality_json));
        insert.addBindValue(QString::fromStdString(r.profile_json));
        insert.addBindValue(QString::fromStdString(r.drift_json));
        run(insert, "insert the profile");
        QSqlQuery id = prepared(
            connection_, "SELECT id FROM profiles WHERE board_id = ? ORDER BY id DESC LIMIT 1");
        id.addBindValue(QString::fromStdString(board_id));
        run(id, "read the profile's id");
        if (id.next()) r.id = id.value(0).toLongLong();
        exec("COMMIT");
    } catch (...) {
        QSqlQuery(database(connection_)).exec("ROLLBACK");
        throw;
    }
    return r;
}

std::vector<BoardSummary> BoardRegistry::boards() {
    QSqlQuery q = prepared(
        connection_,
        "SELECT b.id, b.first_seen_utc, COUNT(p.id), MAX(p.saved_utc), (SELECT passed FROM "
        "profiles l WHERE l.board_id = b.id ORDER BY l.id DESC LIMIT 1) FROM boards b LEFT JOIN "
        "profiles p ON p.board_id = b.id GROUP BY b.id, b.first_seen_utc ORDER BY b.id");
    run(q, "list the boards");
    std::vector<BoardSummary> out;
    while (q.next()) {
        BoardSummary s;
        s.id = q.value(0).toString().toStdString();
        s.first_seen_utc = q.value(1).toString().toStdString();
        s.profiles = q.value(2).toLongLong();
        s.last_saved_utc = q.value(3).toString().toStdString();
        s.last_passed = boolOrNull(q.value(4));
        out.push_back(s);
    }
    return out;
}

std::optional<BoardSummary> BoardRegistry::board(const std::string& id) {
    for (const BoardSummary& b : boards())
        if (b.id == id) return b;
    return std::nullopt;
}

std::vector<ProfileRecord> BoardRegistry::history(const std::string& id) {
    const std::string sql =
        std::string("SELECT ") + kRecordColumns + " FROM profiles WHERE board_id = ? ORDER BY id";
    QSqlQuery q = prepared(connection_, sql.c_str());
    q.addBindValue(QString::fromStdString(id));
    run(q, "read the board's profiles");
    std::vector<ProfileRecord> out;
    while (q.next()) out.push_back(record(q));
    return out;
}

}  // namespace imuwb::registry
