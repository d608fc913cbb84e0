// SPDX-License-Identifier: GPL-3.0-or-later
// The multi-device session's manifest (session_manifest.h): written and read back the same, and
// every malformed field refused with the file and the field named.
#include <QTemporaryDir>
#include <QtTest>

#include "imuwb/io/atomic_file.h"
#include "imuwb/io/session_manifest.h"

using namespace imuwb;

namespace {
io::SessionManifest example() {
    io::SessionManifest m;
    m.recorded_utc = "2026-12-18T07:00:00Z";
    m.devices.push_back({"board", "/dev/ttyUSB0", "native", "board", "", 0.004, 12.5});
    m.devices.push_back({"vn100", "/dev/ttyUSB1", "vectornav", "reference", "board", 0.005,
                         std::nullopt, "vectornav:0100012345"});
    io::StoredAlignment a;
    a.reference = "vn100";
    a.board = "board";
    a.clock_offset_s = 0.25;
    a.clock_offset_sigma_s = 1e-4;
    a.clock_t0_s = 6.0;
    a.clock_drift = 5e-5;
    a.clock_drift_sigma = 1e-6;
    a.device_clock_offset_s = std::nan("");
    a.reference_to_board = Quat(Eigen::AngleAxisd(0.2, Vec3(0, 0, 1)));
    a.mounting_sigma_rad = Vec3(1e-4, 2e-4, 3e-4);
    a.heading_offset_rad = 0.087;
    a.heading_offset_sigma_rad = 1e-3;
    m.alignments.push_back(a);
    return m;
}
}  // namespace

class TestSessionManifest : public QObject {
    Q_OBJECT
  private slots:
    void writtenAndReadBack() {
        QTemporaryDir dir;
        const std::string path = dir.filePath("manifest.json").toStdString();
        io::writeManifest(example(), path);
        QVERIFY(io::isMultiDeviceSession(dir.path().toStdString()));
        const io::SessionManifest m = io::readManifest(path);
        QCOMPARE(m.devices.size(), std::size_t{2});
        QCOMPARE(QString::fromStdString(m.board().name), QString("board"));
        QVERIFY(m.referenceOf("board"));
        QCOMPARE(*m.devices[0].device_clock_at_first_sample_s, 12.5);
        QVERIFY(!m.devices[1].device_clock_at_first_sample_s);
        QCOMPARE(QString::fromStdString(m.devices[1].identity), QString("vectornav:0100012345"));
        QVERIFY(m.devices[0].identity.empty());
        const io::StoredAlignment* a = m.alignment("vn100");
        QVERIFY(a);
        QCOMPARE(a->clock_offset_s, 0.25);
        QVERIFY(std::isnan(a->device_clock_offset_s));
        QVERIFY(a->reference_to_board.angularDistance(example().alignments[0].reference_to_board) <
                1e-12);
        QCOMPARE(a->mounting_sigma_rad.z(), 3e-4);
        QCOMPARE(a->referenceTime(16.0), 16.0 + 0.25 + 5e-5 * 10.0);
    }

    void malformedFieldsAreRefusedByName_data() {
        QTest::addColumn<QString>("from");
        QTest::addColumn<QString>("to");
        QTest::addColumn<QString>("named");
        QTest::newRow("format") << "multi-device session\""
                                << "other\""
                                << "format";
        QTest::newRow("version") << "\"version\": 1"
                                 << "\"version\": 2"
                                 << "version";
        QTest::newRow("name") << "\"name\": \"vn100\""
                              << "\"name\": \"vn 100\""
                              << "devices[1].name";
        QTest::newRow("twice") << "\"name\": \"vn100\""
                               << "\"name\": \"board\""
                               << "devices[1].name";
        QTest::newRow("role") << "\"role\": \"reference\""
                              << "\"role\": \"spare\""
                              << "devices[1].role";
        QTest::newRow("reference of") << "\"reference_of\": \"board\""
                                      << "\"reference_of\": \"x\""
                                      << "devices[1].reference_of";
        QTest::newRow("number") << "\"first_sample_host_s\": 0.004"
                                << "\"first_sample_host_s\": \"a\""
                                << "devices[0].first_sample_host_s";
        QTest::newRow("quaternion") << "\"reference_to_board_wxyz\": ["
                                    << "\"reference_to_board_wxyz\": [2, "
                                    << "reference_to_board_wxyz";
        QTest::newRow("sigma") << "\"mounting_sigma_rad\": ["
                               << "\"mounting_sigma_rad\": [-1, "
                               << "mounting_sigma_rad";
        QTest::newRow("identity") << "\"identity\": \"vectornav:0100012345\""
                                  << "\"identity\": \"vectornav 0100012345\""
                                  << "devices[1].identity";
        QTest::newRow("not json") << "{"
                                  << "["
                                  << "not JSON";
    }

    void malformedFieldsAreRefusedByName() {
        QFETCH(QString, from);
        QFETCH(QString, to);
        QFETCH(QString, named);
        QTemporaryDir dir;
        const QString path = dir.filePath("manifest.json");
        std::string text = io::manifestJson(example());
        const std::size_t at = text.find(from.toStdString());
        QVERIFY2(at != std::string::npos, qPrintable(from));
        text.replace(at, from.size(), to.toStdString());
        io::writeFileAtomically(path.toStdString(), text);
        try {
            io::readManifest(path.toStdString());
            QFAIL("accepted");
        } catch (const std::runtime_error& e) {
            const QString what = e.what();
            QVERIFY2(what.startsWith(path) && what.contains(named), qPrintable(what));
        }
    }
};

QTEST_GUILESS_MAIN(TestSessionManifest)
#include "test_session_manifest.moc"
