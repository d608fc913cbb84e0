// SPDX-License-Identifier: GPL-3.0-or-later
// A reference device on a second port, live (reference_device.h; issue 16, the paper's
// experiment 1): the simulated board and its VectorNav-like reference (a mounting of rpy 3, -2,
// 10 deg, heading 5 deg off, its own clock) on two real ptys; the live alignment recovers the
// mounting and the heading, and the board's batches come out joined with the aligned reference,
// which then agrees with the filter as the truth does (ideal sensors: a few hundredths of a
// degree).
#include <QSignalSpy>
#include <QtTest>

#include "imuwb/device/demo_board.h"
#include "imuwb/device/live_session.h"
#include "imuwb/device/reference_device.h"
#include "imuwb/orientation_error.h"

using namespace imuwb;

class TestReferenceDevice : public QObject {
    Q_OBJECT
  private slots:
    // Both reference formats that carry a clock and a quaternion on its own message or frame.
    void theLiveReferenceIsAlignedAndJoined_data() {
        QTest::addColumn<QString>("format");
        QTest::newRow("xsens") << "xsens";
        QTest::newRow("ximu3") << "ximu3";
    }
    void theLiveReferenceIsAlignedAndJoined() {
        QFETCH(QString, format);
        device::DemoBoard board;
        const QString pty = board.start(
            IMUWB_CLI, {"--protocol", "native", "--scenario", "align-wiggle", "--sensor", "ideal",
                        "--rate", "200", "--speed", "4", "--wait-for-reader", "--reference-device",
                        format, "--reference-rate", "100", "--reference-mounting", "rpy:3,-2,10",
                        "--reference-heading-deg", "5"});
        QVERIFY2(!pty.isEmpty(), qPrintable(board.error()));
        QVERIFY2(board.referencePty().startsWith("/dev/"), qPrintable(board.referencePty()));
        device::LiveSession live;
        device::ReferenceDevice reference;
        reference.setRealignIntervalMs(500);
        QObject::connect(&live, &device::LiveSession::batch, &reference,
                         &device::ReferenceDevice::boardBatch);
        double sum = 0.0;
        std::size_t joined = 0, with_reference = 0, unaligned_with_reference = 0;
        // Batches joined while the reference is aligned still say what the filter learned (the
        // held part of a batch had none, and the filter panel froze).
        std::size_t aligned_batches = 0, aligned_with_learned = 0;
        QObject::connect(
            &reference, &device::ReferenceDevice::joined, this, [&](const device::LiveBatch& b) {
                joined += b.size();
                if (!reference.alignment()) {
                    // The board's frames carry its truth: it is not the reference's.
                    for (const auto& r : b.references) unaligned_with_reference += r.has_value();
                    return;
                }
                ++aligned_batches;
                aligned_with_learned += b.learned[0].has_value();
                for (std::size_t i = 0; i < b.size(); ++i) {
                    if (!b.references[i]) continue;
                    const double e =
                        orientationError(b.estimates[i], *b.references[i]).total_rad / kRadPerDeg;
                    sum += e * e;
                    ++with_reference;
                }
            });
        device::SerialSettings r;
        r.port = board.referencePty();
        reference.open(r, format.toStdString());
        device::SerialSettings s;
        s.port = pty;
        live.filters().setFilter(device::FilterBank::kMain, "robust");
        live.open(s, "native");
        // 15 s of both streams (at speed 4: about 4 s) before the first alignment.
        QTRY_VERIFY_WITH_TIMEOUT(reference.alignment().has_value(), 30000);
        // With 60 s of both (15 s at speed 4) the drift is estimated too.
        QTRY_VERIFY_WITH_TIMEOUT(reference.alignment()->clock_drift_sigma > 0.0, 30000);
        QTest::qWait(12000);
        qInfo("%s", qPrintable(reference.alignmentText()));
        QCOMPARE(unaligned_with_reference, std::size_t{0});
        QVERIFY(joined > 1000);
        QVERIFY(aligned_batches > 10);
        QCOMPARE(aligned_with_learned, aligned_batches);
        const io::StoredAlignment a = *reference.alignment();
        const Quat mounting =
            quatFromEuler({3.0 * kRadPerDeg, -2.0 * kRadPerDeg, 10.0 * kRadPerDeg});
        QVERIFY(a.reference_to_board.angularDistance(mounting) < 0.1 * kRadPerDeg);
        QVERIFY(std::abs(a.heading_offset_rad - 5.0 * kRadPerDeg) < 0.2 * kRadPerDeg);
        QVERIFY(reference.alignmentText().startsWith("aligned"));
        sum = 0.0;
        with_reference = 0;
        QTest::qWait(3000);
        QVERIFY2(with_reference > 1000, qPrintable(QString::number(with_reference)));
        const double rmse = std::sqrt(sum / static_cast<double>(with_reference));
        qInfo(
            "robust against the live aligned reference: RMSE %.3f deg over %zu samples, %zu "
            "joined",
            rmse, with_reference, joined);
        QVERIFY(rmse < 0.1);
        // Nothing is held back for long: what came in went out, but for the last 0.5 s.
        QVERIFY(reference.statistics().samples > 0);
        reference.close();
    }
};

QTEST_GUILESS_MAIN(TestReferenceDevice)
#include "test_reference_device.moc"
