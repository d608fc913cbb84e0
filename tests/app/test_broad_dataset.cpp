// SPDX-License-Identifier: GPL-3.0-or-later
// Reads real BROAD trials from ../shared/datasets/broad (CC BY 4.0, not copied here).
#include <QTemporaryDir>
#include <QtTest>
#include <random>

#include "imuwb/attitude_ekf.h"
#include "imuwb/calib/calibration_run.h"
#include "imuwb/evaluation.h"
#include "imuwb/filter_factory.h"
#include "imuwb/io/atomic_file.h"
#include "imuwb/io/broad_dataset.h"
#include "imuwb/orientation_error.h"
#include "imuwb/reference_alignment.h"

using namespace imuwb;

namespace {
std::string trialPath(const char* name) {
    return std::string(IMUWB_SHARED_DIR) + "/datasets/broad/" + name;
}
}  // namespace

class TestBroadDataset : public QObject {
    Q_OBJECT
  private slots:
    void initTestCase() {
        if (!QFile::exists(QString::fromStdString(trialPath("01_undisturbed_slow_rotation_A.mat"))))
            QSKIP("BROAD trials not found beside the project (../shared/datasets/broad)");
    }

    void readsATrial() {
        const Session s = io::readBroadTrial(trialPath("01_undisturbed_slow_rotation_A.mat"));
        QVERIFY(s.samples.size() > 10000);
        QCOMPARE(s.truth.size(), s.samples.size());
        QCOMPARE(s.scored.size(), s.samples.size());
        QVERIFY(std::abs(s.samples[1].t_s - 1.0 / 285.714) < 1e-4);
        // At rest at the start the accelerometer reads 1 g.
        QVERIFY(std::abs(s.samples[10].acc_mps2.norm() - 9.81) < 0.2);
        std::size_t scored = 0, missing = 0;
        for (std::size_t i = 0; i < s.samples.size(); ++i) {
            scored += s.scored[i];
            missing += isMissing(s.truth[i]);
        }
        QVERIFY(scored > s.samples.size() / 2);
        QVERIFY(missing < s.samples.size() / 10);
    }

    void truthIsNedAndAgreesWithGravity() {
        // At rest, the truth (converted to NED) must predict what the accelerometer reads.
        const Session s = io::readBroadTrial(trialPath("01_undisturbed_slow_rotation_A.mat"));
        std::size_t checked = 0;
        for (std::size_t i = 0; i < 500; ++i) {
            if (isMissing(s.truth[i])) continue;
            const Vec3 predicted = specificForceAtRest_mps2(s.truth[i]).normalized();
            const double angle =
                std::acos(std::clamp(predicted.dot(s.samples[i].acc_mps2.normalized()), -1.0, 1.0));
            QVERIFY2(angle < 0.05, qPrintable(QString("sample %1: %2 rad").arg(i).arg(angle)));
            ++checked;
        }
        QVERIFY(checked > 100);
    }

    void robustFilterMeetsTheBroadTargets() {
        // The targets on the ten trials with the one default parameter set: mean total
        // RMSE <= 3.0 deg and mean inclination RMSE <= 0.8 deg (VQF: 3.03 / 0.76).
        const QStringList trials = QDir(QString(IMUWB_SHARED_DIR) + "/datasets/broad")
                                       .entryList({"*.mat"}, QDir::Files, QDir::Name);
        QCOMPARE(trials.size(), 10);
        double total = 0.0, inclination = 0.0;
        for (const QString& t : trials) {
            const Session s = io::readBroadTrial(trialPath(t.toUtf8().constData()));
            const auto filter = makeFilter("robust");
            const EvaluationResult r = evaluate(*filter, s);
            QVERIFY(r.scored > 10000);
            QCOMPARE(r.rejected, std::size_t(0));
            qInfo("%s: total %.2f heading %.2f inclination %.2f deg", qPrintable(t),
                  r.total_rmse_deg, r.heading_rmse_deg, r.inclination_rmse_deg);
            total += r.total_rmse_deg;
            inclination += r.inclination_rmse_deg;
        }
        total /= trials.size();
        inclination /= trials.size();
        qInfo("mean: total %.3f inclination %.3f deg", total, inclination);
        QVERIFY2(total <= 3.0, qPrintable(QString("mean total RMSE %1 deg").arg(total)));
        QVERIFY2(inclination <= 0.8,
                 qPrintable(QString("mean inclination RMSE %1 deg").arg(inclination)));
    }

    // Measured: on every trial the IMU's rates line up with the optical truth's 2.3-2.6 ms
    // early (docs/estimator.md, "BROAD's clocks"); the dataset's scoring keeps the time stamps as
    // they are. The offset is found from the rates, not from any filter's error.
    void theImuLagsTheOpticalTruth() {
        for (const char* trial :
             {"06_undisturbed_fast_rotation_A.mat", "21_undisturbed_fast_combined.mat"}) {
            Session s = io::readBroadTrial(trialPath(trial));
            const ReferenceOffset r = estimateReferenceOffset(s, s.truth, 0.1);
            qInfo("%s: truth offset %.2f ms, correlation %.3f", trial, 1e3 * r.offset_s,
                  r.correlation);
            QVERIFY2(r.offset_s < -0.0015 && r.offset_s > -0.0035,
                     qPrintable(QString("%1: %2 s").arg(trial).arg(r.offset_s)));
            QVERIFY(r.correlation > 0.95);
            // Aligned, the same filter's inclination error is smaller: part of what BROAD's
            // scoring counts against a filter is the clocks'.
            const auto filter = makeFilter("robust");
            const double as_recorded = evaluate(*filter, s).inclination_rmse_deg;
            shiftReference(s, s.truth, r.offset_s);
            const double aligned = evaluate(*filter, s).inclination_rmse_deg;
            qInfo("  robust inclination %.3f deg as recorded, %.3f aligned", as_recorded, aligned);
            QVERIFY(aligned < as_recorded);
        }
    }

    // A consumer gyro's scale is often 1-3 % off (docs/estimator.md, "The gyro's scale").
    // Measured on trial 21 with every gyro reading x 0.99, before the estimate: robust's
    // inclination RMSE 1.67 -> 10.9 deg, heading 1.80 -> 17.1 deg (the drift made the
    // accelerometer doubted for 110 s and the field refused by the dip gate). With it: 3.2 / 6.5
    // deg, against 1.20 / 1.59 with the true gyro, and the correction 0.83-1.03 % above the true
    // gyro's (the truth: 1.01 %).
    void aGyroScaleErrorIsLearned() {
        const Session s = io::readBroadTrial(trialPath("21_undisturbed_fast_combined.mat"));
        Session scaled = s;
        for (ImuSample& smp : scaled.samples) smp.gyro_radps *= 0.99;
        AttitudeEkf on_true(defaultEkfConfig("robust")), on_scaled(defaultEkfConfig("robust"));
        const EvaluationResult r_true = evaluate(on_true, s),
                               r_scaled = evaluate(on_scaled, scaled);
        const Vec3 learned = on_scaled.gyroScaleCorrection().value_or(Vec3::Zero()) -
                             on_true.gyroScaleCorrection().value_or(Vec3::Zero());
        qInfo(
            "inclination RMSE %.2f deg true gyro, %.2f x 0.99; heading %.2f / %.2f deg; "
            "correction learned %+.2f %+.2f %+.2f %% (truth %+.2f)",
            r_true.inclination_rmse_deg, r_scaled.inclination_rmse_deg, r_true.heading_rmse_deg,
            r_scaled.heading_rmse_deg, 1e2 * learned.x(), 1e2 * learned.y(), 1e2 * learned.z(),
            1e2 * (1.0 / 0.99 - 1.0));
        QVERIFY(r_scaled.inclination_rmse_deg < 3.0 * r_true.inclination_rmse_deg);
        QVERIFY(r_scaled.heading_rmse_deg < 5.0 * r_true.heading_rmse_deg);
        for (int axis = 0; axis < 3; ++axis)
            QVERIFY2(learned[axis] > 0.006 && learned[axis] < 0.013,
                     qPrintable(QString("axis %1: %2").arg(axis).arg(learned[axis])));
    }

    // Measured: BROAD's magnetometer lags its gyro by 10.7-12.6 ms (regressed against the
    // optical truth, time-aligned, on trials 06, 15, 21 and 28) and repeats 29 % of its
    // readings. The filter's own estimate, from the readings alone, must find the same.
    void theMagnetometersDelayIsFound() {
        for (const char* trial :
             {"06_undisturbed_fast_rotation_A.mat", "21_undisturbed_fast_combined.mat"}) {
            const Session s = io::readBroadTrial(trialPath(trial));
            AttitudeEkf robust(defaultEkfConfig("robust"));
            for (const ImuSample& smp : s.samples) robust.update(smp);
            const double delay = robust.state().mag_delay.estimate_s;
            qInfo("%s: magnetometer delay %.2f ms, %zu held readings", trial, 1e3 * delay,
                  robust.rejections().held_mag);
            QVERIFY2(delay > 0.009 && delay < 0.014,
                     qPrintable(QString("%1: %2 s").arg(trial).arg(delay)));
            QVERIFY(robust.rejections().held_mag > s.samples.size() / 10);
        }
    }

    // Real fields at rest wander (BROAD's by up to 1.5 deg/s between half-second means), and a
    // still detection that takes the wander for a turn loses the rest. Measured: the field test's
    // first version (per sample, 0.5 s halves, 0.5 deg/s) cut trial 01's 72.5 s of rest to 19 s;
    // now 72.5 s on 01 and 102.1 s on 04, as before the field test. With its chi-square alone
    // (no turn-rate bound) no rest at all is found on either.
    void theRestOfARealTrialIsAllFoundStill() {
        const struct {
            const char* trial;
            double measured_s;
        } cases[] = {{"01_undisturbed_slow_rotation_A.mat", 72.5},
                     {"04_undisturbed_slow_rotation_with_breaks_A.mat", 102.1}};
        for (const auto& c : cases) {
            const Session s = io::readBroadTrial(trialPath(c.trial));
            calib::CalibrationRequest request;
            request.gyroscope = true;
            const calib::CalibrationRun run = calib::runCalibration(s.samples, request);
            QVERIFY(run.gyroscope.has_value());
            qInfo("%s: %.1f s still", c.trial, run.gyroscope->still_seconds);
            QVERIFY2(run.gyroscope->still_seconds > 0.95 * c.measured_s,
                     qPrintable(
                         QString("%1: %2 s still").arg(c.trial).arg(run.gyroscope->still_seconds)));
        }
    }

    void reportsWhatIsWrong() {
        QTemporaryDir dir;
        const std::string bad = dir.filePath("bad.mat").toStdString();
        io::writeFileAtomically(bad, "this is not a MATLAB file at all, just some text padding");
        try {
            io::readBroadTrial(bad);
            QFAIL("a text file was read as a trial");
        } catch (const std::runtime_error& e) {
            QVERIFY(std::string(e.what()).find(bad) != std::string::npos);
        }
        try {
            io::readBroadTrial(dir.filePath("missing.mat").toStdString());
            QFAIL("a missing file was read");
        } catch (const std::runtime_error& e) {
            QVERIFY(std::string(e.what()).find("missing.mat") != std::string::npos);
            QVERIFY2(std::string(e.what()).find("No such file") != std::string::npos, e.what());
        }
    }

    // Measured: a cut file said "variable 'sampling_rate' is missing" at every cut. Now every cut
    // says it is truncated.
    void aCutFileIsSaidToBeTruncated() {
        const std::string whole =
            io::readWholeFile(trialPath("01_undisturbed_slow_rotation_A.mat"));
        QTemporaryDir dir;
        const std::string cut = dir.filePath("cut.mat").toStdString();
        for (int k = 1; k < 20; ++k) {
            io::writeFileAtomically(cut, std::string_view(whole).substr(0, whole.size() * k / 20));
            try {
                io::readBroadTrial(cut);
                QFAIL(qPrintable(QString("a file cut at %1/20 was read").arg(k)));
            } catch (const std::runtime_error& e) {
                QVERIFY2(std::string(e.what()).find("truncated") != std::string::npos, e.what());
            }
        }
    }

    // Measured: 56 of 100 bit-flipped copies read without complaint (matio does not check the
    // compressed variables' zlib check), one with 41,746 of 56,940 samples then rejected as
    // implausible. Now a flip in a compressed variable fails its check; 40 flips at random
    // places after the header: every one is reported as damage, none read.
    void aFlippedBitIsReportedAsDamage() {
        const std::string whole =
            io::readWholeFile(trialPath("01_undisturbed_slow_rotation_A.mat"));
        QTemporaryDir dir;
        const std::string flipped = dir.filePath("flipped.mat").toStdString();
        std::mt19937 rng(3);
        int read = 0;
        for (int k = 0; k < 40; ++k) {
            std::string bytes = whole;
            const std::size_t at =
                std::uniform_int_distribution<std::size_t>(128, bytes.size() - 1)(rng);
            bytes[at] = static_cast<char>(bytes[at] ^ (1 << (k % 8)));
            io::writeFileAtomically(flipped, bytes);
            try {
                io::readBroadTrial(flipped);
                ++read;
            } catch (const std::runtime_error& e) {
                QVERIFY2(std::string(e.what()).find(flipped) != std::string::npos, e.what());
            }
        }
        QCOMPARE(read, 0);
    }
};

QTEST_GUILESS_MAIN(TestBroadDataset)
#include "test_broad_dataset.moc"
