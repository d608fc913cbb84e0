// SPDX-License-Identifier: GPL-3.0-or-later
// The board registry (registry/board_registry.h; issue 16, point 7) on SQLite and on a real
// PostgreSQL server that the test starts itself (initdb + pg_ctl in a temporary folder, as the
// unprivileged user postgres when run as root): profiles with their drift from the previous
// one, refusals that write nothing, and two benches (two processes) writing 1000 profiles each
// to the same registry, all read back.
#include <unistd.h>
#include <QProcess>
#include <QStandardPaths>
#include <QTcpServer>
#include <QTemporaryDir>
#include <QtTest>

#include <nlohmann/json.hpp>

#include "imuwb/io/calibration_json.h"
#include "imuwb/registry/board_registry.h"
#include "registry_profile.h"

using namespace imuwb;
using registry::BoardRegistry;
using registry::RegistryLocation;

namespace {

std::string profileJson(double hard_iron_x_uT) {
    return test::registryProfileJson("sim", hard_iron_x_uT);
}

// A throwaway PostgreSQL server on a free local port, stopped and removed with the object.
class PostgresServer {
  public:
    PostgresServer() {
        const QStringList bins =
            QDir("/usr/lib/postgresql").entryList(QDir::Dirs | QDir::NoDotAndDotDot, QDir::Name);
        if (bins.isEmpty()) {
            why_ = "no PostgreSQL under /usr/lib/postgresql (./workbench setup installs it)";
            return;
        }
        bin_ = "/usr/lib/postgresql/" + bins.last() + "/bin/";
        QTcpServer probe;
        probe.listen(QHostAddress::LocalHost, 0);
        port_ = probe.serverPort();
        probe.close();
        data_ = dir_.filePath("data");
        // initdb refuses root: the server runs as postgres, which needs the folder.
        as_root_ = ::getuid() == 0;
        if (as_root_) QProcess::execute("chown", {"postgres:postgres", dir_.path()});
        if (!run(bin_ + "initdb", {"-D", data_, "-U", "imuwb", "--auth=trust", "-E", "UTF8"}))
            return;
        if (!run(bin_ + "pg_ctl", {"-D", data_, "-l", dir_.filePath("log"), "-w", "-o",
                                   QString("-p %1 -k %2 -c listen_addresses=127.0.0.1 -c fsync=off")
                                       .arg(port_)
                                       .arg(dir_.path()),
                                   "start"}))
            return;
        started_ = true;
        if (!run(bin_ + "createdb",
                 {"-h", "127.0.0.1", "-p", QString::number(port_), "-U", "imuwb", "boards"}))
            return;
        ready_ = true;
    }
    ~PostgresServer() {
        if (started_) run(bin_ + "pg_ctl", {"-D", data_, "-m", "fast", "-w", "stop"});
    }
    bool ready() const { return ready_; }
    const QString& why() const { return why_; }
    std::string url() const {
        return "postgresql://imuwb@127.0.0.1:" + std::to_string(port_) + "/boards";
    }

  private:
    bool run(const QString& program, const QStringList& args) {
        QProcess p;
        if (as_root_)
            p.start("runuser", QStringList{"-u", "postgres", "--", program} + args);
        else
            p.start(program, args);
        p.waitForFinished(60000);
        if (p.exitStatus() == QProcess::NormalExit && p.exitCode() == 0) return true;
        why_ = program + " failed: " + QString::fromUtf8(p.readAllStandardError()) +
               QString::fromUtf8(p.readAllStandardOutput());
        return false;
    }
    QTemporaryDir dir_;
    QString bin_, data_, why_;
    quint16 port_ = 0;
    bool as_root_ = false, started_ = false, ready_ = false;
};

}  // namespace

class TestBoardRegistry : public QObject {
    Q_OBJECT

    void profilesAndDrift(const RegistryLocation& where) {
        BoardRegistry reg(where);
        const auto first = reg.add("SN-0001", profileJson(10.0), "bench-a");
        QVERIFY(first.drift_json.empty());
        QCOMPARE(first.passed, std::optional<bool>(true));
        const auto second = reg.add("SN-0001", profileJson(12.5), "bench-b");
        const auto drift = nlohmann::json::parse(second.drift_json);
        QVERIFY2(drift.contains("mag_hard_iron_err_pct_field"), second.drift_json.c_str());
        QVERIFY(drift["mag_hard_iron_err_pct_field"].get<double>() > 1.0);
        reg.add("SN-0002", profileJson(10.0), "bench-a");
        const auto boards = reg.boards();
        QCOMPARE(boards.size(), std::size_t{2});
        QCOMPARE(boards[0].profiles, 2LL);
        const auto history = reg.history("SN-0001");
        QCOMPARE(history.size(), std::size_t{2});
        QCOMPARE(QString::fromStdString(history[1].bench), QString("bench-b"));
        // Refused, and nothing written: a bad id, a profile that is no profile.
        QVERIFY_THROWS_EXCEPTION(registry::RegistryError, reg.add("bad id", profileJson(1), "x"));
        QVERIFY_THROWS_EXCEPTION(std::exception, reg.add("SN-0003", "{\"schema\": 1}", "x"));
        QCOMPARE(reg.boards().size(), std::size_t{2});
    }

    void twoBenches(const std::string& location) {
        QTemporaryDir dir;
        const QString profile = dir.filePath("p.json");
        QFile f(profile);
        QVERIFY(f.open(QIODevice::WriteOnly));
        f.write(QByteArray::fromStdString(profileJson(10.0)));
        f.close();
        long long before = 0;
        {
            BoardRegistry reg(RegistryLocation::parse(location));
            for (const auto& s : reg.boards()) before += s.profiles;
        }
        QProcess a, b;
        const QString where = QString::fromStdString(location);
        a.start(IMUWB_REGISTRY_WRITER, {where, profile, "bench-a", "1000", "A-1", "A-2", "SHARED"});
        b.start(IMUWB_REGISTRY_WRITER, {where, profile, "bench-b", "1000", "B-1", "SHARED"});
        QVERIFY(a.waitForFinished(600000));
        QVERIFY(b.waitForFinished(600000));
        QVERIFY2(a.exitCode() == 0, a.readAllStandardError().constData());
        QVERIFY2(b.exitCode() == 0, b.readAllStandardError().constData());
        BoardRegistry reg(RegistryLocation::parse(location));
        long long total = 0;
        for (const auto& s : reg.boards()) total += s.profiles;
        QCOMPARE(total - before, 2000LL);
        // The shared board got both benches' profiles, each compared with the one before it.
        const auto shared = reg.history("SHARED");
        QCOMPARE(shared.size(), std::size_t{333 + 500});
        for (std::size_t k = 1; k < shared.size(); ++k) QVERIFY(!shared[k].drift_json.empty());
    }

  private slots:
    void locationsAreParsedOrRefused() {
        const auto pg = RegistryLocation::parse("postgresql://bench:secret@db.local:6543/boards");
        QVERIFY(pg.postgresql);
        QCOMPARE(pg.port, 6543);
        QCOMPARE(QString::fromStdString(pg.describe()),
                 QString("postgresql://bench@db.local:6543/boards"));
        QCOMPARE(QString::fromStdString(RegistryLocation::parse("sqlite:/x/b.sqlite").path),
                 QString("/x/b.sqlite"));
        for (const char* bad : {"postgresql://host/db", "postgresql://u@h:99999/db", "sqlite:"})
            QVERIFY_THROWS_EXCEPTION(registry::RegistryError, RegistryLocation::parse(bad));
    }

    void sqliteKeepsProfilesAndTheirDrift() {
        QTemporaryDir dir;
        profilesAndDrift(RegistryLocation::parse(dir.filePath("boards.sqlite").toStdString()));
    }

    void sqliteTwoBenchesLoseNothing() {
        QTemporaryDir dir;
        twoBenches(dir.filePath("boards.sqlite").toStdString());
    }

    void postgresqlKeepsProfilesAndTwoBenchesLoseNothing() {
        PostgresServer server;
        QVERIFY2(server.ready(), qPrintable(server.why()));
        profilesAndDrift(RegistryLocation::parse(server.url()));
        twoBenches(server.url());
    }
};

QTEST_GUILESS_MAIN(TestBoardRegistry)
#include "test_board_registry.moc"
