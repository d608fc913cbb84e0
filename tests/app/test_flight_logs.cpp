// SPDX-License-Identifier: GPL-3.0-or-later
// The estimators on two real multirotor flights that went wrong (../shared/datasets/px4-flights,
// MIT, not copied here), scored against PX4's own estimate as a user's `evaluate` does. Each
// case is a failure that was measured (docs/estimator.md, docs/flight-logs.md).
#include <QtTest>

#include "imuwb/evaluation.h"
#include "imuwb/filter_factory.h"
#include "imuwb/io/session_loader.h"

using namespace imuwb;

namespace {
std::string flight(const char* name) {
    return std::string(IMUWB_SHARED_DIR) + "/datasets/px4-flights/" + name;
}

EvaluationResult score(const char* filter, const Session& s, double to_s = 1e9) {
    EvaluationOptions options;
    options.to_s = to_s;
    const auto f = makeFilter(filter);
    const EvaluationResult r = evaluate(*f, s, options);
    qInfo("%s: total %.2f heading %.2f inclination %.2f (p99 %.2f) deg", filter, r.total_rmse_deg,
          r.heading_rmse_deg, r.inclination_rmse_deg, r.inclination_p99_deg);
    return r;
}

// The target on ekf_failure.ulg before the crash: inclination RMSE <= 2.5 deg, p99 <= 5.
void verifyTiltTarget(const EvaluationResult& r) {
    QVERIFY2(r.inclination_rmse_deg <= 2.5, qPrintable(QString::number(r.inclination_rmse_deg)));
    QVERIFY2(r.inclination_p99_deg <= 5.0, qPrintable(QString::number(r.inclination_p99_deg)));
}
}  // namespace

class TestFlightLogs : public QObject {
    Q_OBJECT
  private slots:
    void initTestCase() {
        if (!QFile::exists(QString::fromStdString(flight("ekf_failure.ulg"))))
            QSKIP("the PX4 flights are not beside the project (../shared/datasets/px4-flights)");
    }

    // Strong vibration and seconds-long accelerations of 3-6 m/s^2 (GPS says so): the robust
    // filter took them as gravity and learned a wrong gyro bias (36.7 deg of inclination RMSE
    // over the flight, 15 deg before the crash). The target before the crash: RMSE
    // <= 2.5 deg, p99 <= 5 deg.
    void robustKeepsTheTiltOnAVibratingMultirotor() {
        const Session s = io::loadSession(flight("ekf_failure.ulg"));
        const EvaluationResult r = score("robust", s, 60.0);
        verifyTiltTarget(r);
        if (QTest::currentTestFailed()) return;
        // The gyro alone, as evaluate shows it: aiding must not be far worse.
        const EvaluationResult gyro = score("gyro", s, 60.0);
        QVERIFY(r.inclination_rmse_deg < 2.0 * gyro.inclination_rmse_deg);
    }

    // The paper's filter on the same flight: its kinetic term sees the accelerations only
    // through the norm (second order in a horizontal acceleration) and its three-axis
    // magnetometer update, disturbed by a few microtesla with the motors' currents, tilted it
    // (3.38 deg RMSE, p99 7.68 before the sustained-innovation levels). Same target.
    void thePapersFilterKeepsTheTiltOnAVibratingMultirotor() {
        const Session s = io::loadSession(flight("ekf_failure.ulg"));
        verifyTiltTarget(score("paper", s, 60.0));
    }

    // The magnetometer swings between 24 and 280 uT while the motors run; PX4 never fuses it.
    // The robust filter learned a reference from it and drifted 54 deg off PX4's heading; the
    // paper's three-axis update let it tilt the estimate (27.5 deg of inclination).
    void aDisturbedMagnetometerNeitherTurnsNorTilts() {
        const Session s = io::loadSession(flight("battery_brownout.ulg"));
        const EvaluationResult robust = score("robust", s);
        QVERIFY2(robust.heading_rmse_deg < 5.0,
                 qPrintable(QString::number(robust.heading_rmse_deg)));
        QVERIFY(robust.inclination_rmse_deg < 1.5);
        const EvaluationResult paper = score("paper", s);
        QVERIFY2(paper.inclination_rmse_deg < 1.5,
                 qPrintable(QString::number(paper.inclination_rmse_deg)));
    }
};

QTEST_GUILESS_MAIN(TestFlightLogs)
#include "test_flight_logs.moc"
