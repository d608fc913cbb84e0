// SPDX-License-Identifier: GPL-3.0-or-later
// The 3-D attitude view under a real X server (xvfb-run): it renders the model (not a blank
// frame), its orientation follows the input, the reference ghost shows, and a model that cannot
// be read is an error. Screenshots go to the build folder.
#include <QApplication>
#include <QDir>
#include <QtTest>
#include <numbers>

#include "imuwb/views/attitude_view.h"
#include "imuwb/views/magnetometer_cloud_view.h"

using namespace imuwb;

namespace {

// Pixels close to the solid model's green (shading varies: a loose test on the hue).
struct GreenPixels {
    int count = 0;
    QPointF centroid;
};

GreenPixels green(const QImage& img) {
    GreenPixels g;
    double sx = 0, sy = 0;
    for (int y = 0; y < img.height(); ++y)
        for (int x = 0; x < img.width(); ++x) {
            const QColor c = img.pixelColor(x, y);
            if (c.green() > 60 && c.green() > c.red() * 1.6 && c.green() > c.blue() * 1.3) {
                ++g.count;
                sx += x;
                sy += y;
            }
        }
    if (g.count) g.centroid = QPointF(sx / g.count, sy / g.count);
    return g;
}

int differingPixels(const QImage& a, const QImage& b) {
    int n = 0;
    for (int y = 0; y < a.height(); ++y)
        for (int x = 0; x < a.width(); ++x) n += a.pixel(x, y) != b.pixel(x, y);
    return n;
}

QString screenshotPath(const QString& name) {
    QDir().mkpath(IMUWB_SCREENSHOT_DIR);
    return QString(IMUWB_SCREENSHOT_DIR) + "/" + name;
}

}  // namespace

class TestAttitudeView : public QObject {
    Q_OBJECT
  private slots:
    void initTestCase() {
        const QString platform = QGuiApplication::platformName();
        if (platform == "offscreen" || platform == "minimal")
            QSKIP("OpenGL widgets need an X server: run under xvfb-run");
    }

    void rendersTheModelAndFollowsTheAttitude() {
        views::AttitudeView view(views::AttitudeView::defaultModelPath());
        view.resize(640, 480);
        view.show();
        QVERIFY(QTest::qWaitForWindowExposed(&view));
        QTest::qWait(100);
        const QImage level = view.grabFramebuffer();
        QVERIFY(level.save(screenshotPath("attitude_level.png")));
        const GreenPixels g0 = green(level);
        QVERIFY2(g0.count > 0.01 * level.width() * level.height(),
                 qPrintable(QString("only %1 model pixels").arg(g0.count)));

        view.setAttitude(Quat(Eigen::AngleAxisd(std::numbers::pi / 2, Vec3::UnitZ())) *
                         Quat(Eigen::AngleAxisd(0.5, Vec3::UnitX())));
        QTest::qWait(100);
        const QImage turned = view.grabFramebuffer();
        QVERIFY(turned.save(screenshotPath("attitude_yaw90_roll30.png")));
        const GreenPixels g1 = green(turned);
        QVERIFY(g1.count > 0.005 * turned.width() * turned.height());
        QVERIFY2(differingPixels(level, turned) > 0.01 * level.width() * level.height(),
                 "the view did not change with the attitude");
        QVERIFY(g0.centroid != g1.centroid);

        // The same attitude renders the same frame.
        view.setAttitude(Quat::Identity());
        QTest::qWait(100);
        QCOMPARE(differingPixels(level, view.grabFramebuffer()), 0);
    }

    void showsTheReferenceAsAGhost() {
        views::AttitudeView view(views::AttitudeView::defaultModelPath());
        view.resize(640, 480);
        view.show();
        QVERIFY(QTest::qWaitForWindowExposed(&view));
        QTest::qWait(100);
        const QImage alone = view.grabFramebuffer();
        view.setReference(Quat(Eigen::AngleAxisd(0.6, Vec3::UnitY())));
        QTest::qWait(100);
        const QImage ghost = view.grabFramebuffer();
        QVERIFY(ghost.save(screenshotPath("attitude_with_reference.png")));
        QVERIFY(differingPixels(alone, ghost) > 1000);
        view.setReference(std::nullopt);
        QTest::qWait(100);
        QCOMPARE(differingPixels(alone, view.grabFramebuffer()), 0);
    }

    // Issue 15, point 5: estimate and ghost z-fought into speckles when they coincided (the
    // normal case after calibration). Coincident, the ghost must still show (its outline), and
    // a turn too small to move an edge by a pixel must not flip more pixels with the ghost than
    // without it (z-fighting speckles change with any change of pose). The nose is orange.
    void aCoincidentReferenceDoesNotZFight() {
        views::AttitudeView view(views::AttitudeView::defaultModelPath());
        view.resize(640, 480);
        view.show();
        QVERIFY(QTest::qWaitForWindowExposed(&view));
        const Quat q(Eigen::AngleAxisd(0.4, Vec3(0.3, -0.5, 0.8).normalized()));
        const Quat nudged = q * Quat(Eigen::AngleAxisd(2e-4, Vec3(1.0, 1.0, 0.0).normalized()));
        auto render = [&](const Quat& attitude, bool with_reference) {
            view.setAttitude(attitude);
            view.setReference(with_reference ? std::optional(attitude) : std::nullopt);
            QTest::qWait(100);
            return view.grabFramebuffer();
        };
        const QImage alone = render(q, false), alone_nudged = render(nudged, false);
        const QImage both = render(q, true), both_nudged = render(nudged, true);
        QVERIFY(both.save(screenshotPath("attitude_coincident_reference.png")));
        QVERIFY2(differingPixels(alone, both) > 300,
                 qPrintable(QString::number(differingPixels(alone, both))));
        const int flips_alone = differingPixels(alone, alone_nudged);
        const int flips_both = differingPixels(both, both_nudged);
        QVERIFY2(flips_both <= flips_alone + 100,
                 qPrintable(QString("%1 pixels flip with the ghost, %2 without")
                                .arg(flips_both)
                                .arg(flips_alone)));
        int nose = 0;
        for (int y = 0; y < alone.height(); ++y)
            for (int x = 0; x < alone.width(); ++x) {
                const QColor a = alone.pixelColor(x, y);
                nose += a.red() > 200 && a.green() > 90 && a.green() < 190 && a.blue() < 90;
            }
        QVERIFY2(nose > 100, qPrintable(QString("nose pixels %1").arg(nose)));
    }

    // Issue 15, point 5: the wizard's magnetometer sphere was clipped left and right and its
    // Y label cut. In a tall and in a wide view the outermost pixel rows and columns are the
    // background: the sphere, its axes and their labels are inside.
    void theMagnetometerSphereIsFullyInView() {
        for (const QSize size : {QSize(420, 640), QSize(820, 360)}) {
            views::MagnetometerCloudView view;
            view.resize(size);
            view.show();
            QVERIFY(QTest::qWaitForWindowExposed(&view));
            std::vector<Vec3> ring;  // samples on the unit sphere's equator, and the poles
            for (int k = 0; k < 360; ++k)
                ring.emplace_back(std::cos(k * std::numbers::pi / 180.0),
                                  std::sin(k * std::numbers::pi / 180.0), 0.0);
            ring.emplace_back(0, 0, 1);
            ring.emplace_back(0, 0, -1);
            view.setCloud(ring, {});
            QTest::qWait(400);  // its 10 Hz redraw
            const QImage shot = view.grabFramebuffer();
            QVERIFY(shot.save(screenshotPath(
                QString("magnetometer_sphere_%1x%2.png").arg(size.width()).arg(size.height()))));
            const QRgb background = shot.pixel(1, 1);
            int touching = 0;
            for (int x = 0; x < shot.width(); ++x)
                touching += (shot.pixel(x, 0) != background) +
                            (shot.pixel(x, shot.height() - 1) != background);
            for (int y = 0; y < shot.height(); ++y)
                touching += (shot.pixel(0, y) != background) +
                            (shot.pixel(shot.width() - 1, y) != background);
            QVERIFY2(touching == 0, qPrintable(QString("%1 edge pixels drawn at %2 x %3")
                                                   .arg(touching)
                                                   .arg(size.width())
                                                   .arg(size.height())));
            // And it is not a speck: the sphere spans most of the shorter side.
            int drawn_rows = 0;
            for (int y = 0; y < shot.height(); ++y)
                if (shot.pixel(shot.width() / 2, y) != background) ++drawn_rows;
            QVERIFY2(drawn_rows > 0.5 * std::min(shot.width(), shot.height()),
                     qPrintable(QString::number(drawn_rows)));
        }
    }

    void refusesAModelItCannotRead() {
        QVERIFY_THROWS_EXCEPTION(std::runtime_error, views::AttitudeView("/nonexistent/board.obj"));
    }
};

int main(int argc, char** argv) {
    // Without an X server QApplication would abort: start offscreen so the test can skip.
    if (qEnvironmentVariableIsEmpty("DISPLAY") && qEnvironmentVariableIsEmpty("QT_QPA_PLATFORM"))
        qputenv("QT_QPA_PLATFORM", "offscreen");
    views::VtkView::configureDefaultSurfaceFormat();
    QApplication app(argc, argv);
    TestAttitudeView test;
    return QTest::qExec(&test, argc, argv);
}

#include "test_attitude_view.moc"
