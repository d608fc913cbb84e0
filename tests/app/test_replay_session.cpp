// SPDX-License-Identifier: GPL-3.0-or-later
// Replaying files in the GUI's data path (replay_session.h): a BROAD trial with its optical
// truth, a raw recording decoded as it was live, seeking, re-filtering after a parameter
// change, a second filter beside the first, and files that cannot be replayed.
#include <QSignalSpy>
#include <QTemporaryDir>
#include <QtTest>
#include <algorithm>

#include "imuwb/device/recorder.h"
#include "imuwb/device/replay_session.h"
#include "imuwb/protocol/encoder.h"
#include "imuwb/sim/simulator.h"

using imuwb::device::LiveBatch;
using imuwb::device::ReplaySession;

namespace {
QString broadTrial() {
    return QString(IMUWB_SHARED_DIR) + "/datasets/broad/01_undisturbed_slow_rotation_A.mat";
}

// Seeks and refilters run on a worker thread: wait until the views have the result.
bool settled(const ReplaySession& r) {
    return QTest::qWaitFor([&] { return !r.busy(); }, 20000);
}

// Everything emitted after a restart, as one batch.
struct Collector {
    LiveBatch all;
    int restarts = 0;
    explicit Collector(ReplaySession& r) {
        QObject::connect(&r, &ReplaySession::restarted, [this] {
            all.clear();
            ++restarts;
        });
        QObject::connect(&r, &ReplaySession::batch,
                         [this](const LiveBatch& b) { all.append(b, 0, b.size()); });
    }
};
}  // namespace

class TestReplaySession : public QObject {
    Q_OBJECT
  private slots:
    void broadTrialReplaysWithItsTruthAndSeeks() {
        ReplaySession replay;
        Collector got(replay);
        replay.open(broadTrial());
        QVERIFY(settled(replay));
        // Said as what it is, not as the field it came in (issue 15: "(reference: truth)").
        QCOMPARE(QString::fromStdString(replay.referenceDescription()),
                 QString("optical motion capture (the dataset's ground truth)"));
        QVERIFY(replay.endSeconds() - replay.startSeconds() > 60.0);
        QVERIFY(got.all.size() <= 1);  // at the start: the first sample at most

        replay.seek(replay.startSeconds() + 90.0);
        QVERIFY(settled(replay));
        QVERIFY(got.all.size() > 1000);
        // The context before the playhead, not the whole trial.
        const double span = got.all.samples.back().t_s - got.all.samples.front().t_s;
        QVERIFY2(span <= ReplaySession::kContextSeconds + 0.1, qPrintable(QString::number(span)));
        QVERIFY(std::abs(got.all.samples.back().t_s - replay.positionSeconds()) < 0.05);
        std::size_t with_reference = 0;
        for (const auto& r : got.all.references) with_reference += r.has_value();
        QVERIFY(with_reference > got.all.size() / 2);
        QCOMPARE(got.all.estimates.size(), got.all.size());
        QVERIFY(got.all.comparison.empty());

        // Back and forth again: the filters run from the start, so the result is the same.
        const imuwb::Quat at_90 = got.all.estimates.back();
        replay.seek(replay.startSeconds() + 10.0);
        QVERIFY(settled(replay));
        replay.seek(replay.startSeconds() + 90.0);
        QVERIFY(settled(replay));
        QVERIFY(got.all.estimates.back().angularDistance(at_90) < 1e-12);
    }

    void aParameterChangeRefiltersAndASecondFilterRunsBeside() {
        ReplaySession replay;
        Collector got(replay);
        replay.open(broadTrial());
        QVERIFY(settled(replay));
        replay.seek(replay.startSeconds() + 60.0);
        QVERIFY(settled(replay));
        const imuwb::Quat before = got.all.estimates.back();
        auto config = *replay.filters().config(0);
        config.acc_noise_mps2 *= 50.0;  // trust the accelerometer far less
        replay.filters().setConfig(0, config);
        replay.filters().setFilter(1, "gyro");
        replay.refilter();
        QVERIFY(settled(replay));
        QCOMPARE(got.all.comparison.size(), got.all.size());
        QVERIFY(got.all.estimates.back().angularDistance(before) > 1e-6);
        QVERIFY(got.all.comparison.back().angularDistance(got.all.estimates.back()) > 1e-6);
    }

    // The views are told what the filters have learned (gyro bias, the magnetometer's delay, the
    // gyro's scale) with the batch whose last sample it follows: the GUI showed none of it and
    // only `evaluate` printed the delay and the scale.
    void batchesSayWhatTheFiltersHaveLearned() {
        ReplaySession replay;
        Collector got(replay);
        replay.open(broadTrial());
        QVERIFY(settled(replay));
        replay.filters().setFilter(1, "gyro");
        replay.seek(replay.startSeconds() + 60.0);
        QVERIFY(settled(replay));
        QVERIFY(got.all.size() > 1000);
        QVERIFY(got.all.learned[0].has_value());
        QVERIFY(got.all.learned[1].has_value());
        const auto now = replay.filters().learned(0);
        QVERIFY(now.has_value());
        const imuwb::device::LearnedState& shown = *got.all.learned[0];
        // robust estimates all three, and what the batch says is the filter's state at its end.
        QVERIFY(shown.gyro_bias_radps && shown.mag_delay_s && shown.gyro_scale);
        QVERIFY(shown.gyro_bias_radps->norm() > 1e-4);  // BROAD's gyro: 0.2-0.5 deg/s
        QCOMPARE(*shown.gyro_bias_radps, *now->gyro_bias_radps);
        QCOMPARE(*shown.mag_delay_s, *now->mag_delay_s);
        QCOMPARE(*shown.gyro_scale, *now->gyro_scale);
        // The integrator learns nothing and says so, rather than a bias of zero.
        QVERIFY(!got.all.learned[1]->gyro_bias_radps && !got.all.learned[1]->mag_delay_s &&
                !got.all.learned[1]->gyro_scale);

        // A part of a batch that does not reach its end does not carry the state at the end.
        LiveBatch head;
        head.append(got.all, 0, got.all.size() / 2);
        QVERIFY(!head.learned[0] && !head.learned[1]);
        LiveBatch tail;
        tail.append(got.all, got.all.size() / 2, got.all.size());
        QVERIFY(tail.learned[0].has_value());
        tail.clear();
        QVERIFY(!tail.learned[0]);
    }

    // Fixed: the catch-up ran on the GUI thread (50-170 ms at the end of a BROAD trial).
    void catchUpRunsOnAWorkerAndOnlyTheLastOneIsShown() {
        ReplaySession direct;
        direct.open(broadTrial());
        QVERIFY(settled(direct));
        Collector expected(direct);
        direct.seek(direct.startSeconds() + 90.0);
        QVERIFY(settled(direct));
        const imuwb::Quat at_90 = expected.all.estimates.back();

        ReplaySession replay;
        replay.open(broadTrial());
        QVERIFY(settled(replay));
        Collector got(replay);
        replay.seek(replay.startSeconds() + 90.0);
        // Nothing has reached the views yet: they keep what they show until it is done.
        QVERIFY(replay.busy());
        QCOMPARE(got.restarts, 0);
        QCOMPARE(replay.positionSeconds(), replay.startSeconds() + 90.0);
        // Seeks while it runs cancel it; only the last one reaches the views.
        replay.seek(replay.startSeconds() + 10.0);
        replay.seek(replay.startSeconds() + 90.0);
        QVERIFY(settled(replay));
        QCOMPARE(got.restarts, 1);
        QVERIFY(got.all.estimates.back().angularDistance(at_90) < 1e-12);
    }

    // A refilter after an edit, cancelled by a seek forward, must still start from the start:
    // going on from the old filters' state would mix the old parameters into the new run.
    void aCancelledRefilterStillRunsFromTheStart() {
        auto edit = [](ReplaySession& r) {
            auto config = *r.filters().config(0);
            config.acc_noise_mps2 *= 50.0;
            r.filters().setConfig(0, config);
        };
        ReplaySession direct;
        direct.open(broadTrial());
        QVERIFY(settled(direct));
        edit(direct);
        direct.refilter();
        Collector expected(direct);
        direct.seek(direct.startSeconds() + 200.0);
        QVERIFY(settled(direct));

        ReplaySession replay;
        replay.open(broadTrial());
        replay.seek(replay.startSeconds() + 60.0);
        QVERIFY(settled(replay));
        Collector got(replay);
        edit(replay);
        replay.refilter();
        replay.seek(replay.startSeconds() + 200.0);  // forward, past the context
        QVERIFY(settled(replay));
        QVERIFY(got.all.estimates.back().angularDistance(expected.all.estimates.back()) < 1e-12);
    }

    // Playing on while a refilter runs: every sample after the playhead's start is played
    // once, in order (what the calibration wizard relies on).
    void playingThroughARefilterPlaysEverySampleOnce() {
        ReplaySession replay;
        replay.open(broadTrial());
        replay.seek(replay.endSeconds() - 20.0);
        QVERIFY(settled(replay));
        const double from = replay.positionSeconds();
        std::vector<double> played;
        QObject::connect(&replay, &ReplaySession::played, [&](const LiveBatch& b) {
            for (const auto& x : b.samples) played.push_back(x.t_s);
        });
        replay.setSpeed(20.0);
        replay.play();
        QTest::qWait(300);
        replay.refilter();
        QVERIFY(replay.busy());
        QTRY_VERIFY_WITH_TIMEOUT(!replay.playing(), 20000);
        QVERIFY(settled(replay));
        std::size_t expected = 0;
        for (const auto& x : replay.session().samples) expected += x.t_s > from;
        QCOMPARE(played.size(), expected);
        QVERIFY(std::is_sorted(played.begin(), played.end()));
        QVERIFY(std::adjacent_find(played.begin(), played.end()) == played.end());
    }

    void playsToTheEndAndStops() {
        ReplaySession replay;
        replay.open(broadTrial());
        QVERIFY(settled(replay));
        replay.seek(replay.endSeconds() - 20.0);
        QVERIFY(settled(replay));
        replay.setSpeed(50.0);
        QSignalSpy playing(&replay, &ReplaySession::playingChanged);
        QSignalSpy position(&replay, &ReplaySession::positionChanged);
        replay.play();
        QTRY_VERIFY_WITH_TIMEOUT(!replay.playing(), 10000);
        QCOMPARE(replay.positionSeconds(), replay.endSeconds());
        QVERIFY(position.count() > 3);
        QCOMPARE(playing.count(), 2);
    }

    void rawRecordingReplaysThroughTheDecoders() {
        QTemporaryDir dir;
        const std::string name = dir.filePath("rec").toStdString();
        imuwb::sim::SimulationSpec spec;
        spec.scenario = "tumble";
        spec.duration_s = 5.0;
        spec.rate_hz = 100.0;
        const auto sim = imuwb::sim::simulate(spec);
        {
            imuwb::device::Recorder rec(name, {{"board", "test"}});
            for (std::size_t i = 0; i < sim.session.samples.size(); ++i) {
                imuwb::protocol::WireSample w;
                w.sample = sim.session.samples[i];
                w.sequence = static_cast<std::uint32_t>(i);
                w.reference = sim.session.truth[i];
                rec.rawBytes(static_cast<std::int64_t>(w.sample.t_s * 1e9),
                             imuwb::protocol::encodeSample("native", w));
            }
            rec.close();
        }
        ReplaySession replay;
        Collector got(replay);
        replay.open(QString::fromStdString(name + ".raw"));
        QVERIFY(settled(replay));
        QCOMPARE(QString::fromStdString(replay.referenceDescription()),
                 QString("recorded reference"));
        QCOMPARE(replay.session().samples.size(), sim.session.samples.size());
        replay.seek(replay.endSeconds());
        QVERIFY(settled(replay));
        QCOMPARE(got.all.size(), sim.session.samples.size());
        // The reference came through the native frame.
        QVERIFY(got.all.references.back()->angularDistance(sim.session.truth.back()) < 1e-3);
    }

    void flightLogReplaysWithTheAutopilotsAttitude() {
        ReplaySession replay;
        Collector got(replay);
        replay.open(QString(IMUWB_SHARED_DIR) + "/datasets/px4-ulog/sample_log_small.ulg");
        QVERIFY(settled(replay));
        QCOMPARE(QString::fromStdString(replay.referenceDescription()),
                 QString("PX4's EKF2 (vehicle_attitude)"));
        replay.seek(replay.endSeconds());
        QVERIFY(settled(replay));
        QVERIFY(got.all.size() > 100);
        std::size_t with_reference = 0;
        for (const auto& r : got.all.references) with_reference += r.has_value();
        QVERIFY(with_reference > got.all.size() / 2);
    }

    void filesThatCannotBeReplayedSayWhyAndKeepTheOpenOne() {
        ReplaySession replay;
        replay.open(broadTrial());
        QVERIFY(settled(replay));
        const std::size_t n = replay.session().samples.size();
        QTemporaryDir dir;
        const QString garbage = dir.filePath("garbage.csv");
        QFile f(garbage);
        QVERIFY(f.open(QIODevice::WriteOnly));
        f.write("this is not,a session\n1,2\n");
        f.close();
        for (const QString& path : {garbage, dir.filePath("missing.mat"), dir.filePath("x.txt")}) {
            try {
                replay.open(path);
                QFAIL(qPrintable(path + " was accepted"));
            } catch (const std::exception& e) {
                QVERIFY2(QString(e.what()).contains(QFileInfo(path).fileName()), e.what());
            }
        }
        QCOMPARE(replay.session().samples.size(), n);
        QVERIFY(replay.isOpen());
    }
};

QTEST_GUILESS_MAIN(TestReplaySession)
#include "test_replay_session.moc"
