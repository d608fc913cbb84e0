// SPDX-License-Identifier: GPL-3.0-or-later
// imu-workbench: the GUI. With --demo it starts the simulated board (imu-workbench-cli board,
// on a pseudo-terminal) and connects to it; --screenshot and --quit-after are for docs and
// tests.
#include <QApplication>
#include <QCommandLineParser>
#include <QDir>
#include <QElapsedTimer>
#include <QProcess>
#include <QScreen>
#include <QTimer>
#include <cstdio>

#include "imuwb/device/live_session.h"
#include "imuwb/views/main_window.h"
#include "imuwb/views/vtk_view.h"

int main(int argc, char** argv) {
    QElapsedTimer started;
    started.start();
    imuwb::views::VtkView::configureDefaultSurfaceFormat();
    QApplication app(argc, argv);
    QApplication::setOrganizationName("imu-workbench");
    QApplication::setApplicationName("imu-workbench");
    qRegisterMetaType<imuwb::device::LiveBatch>();

    QCommandLineParser cli;
    cli.setApplicationDescription("IMU Workbench: calibration and live attitude for IMU boards");
    cli.addHelpOption();
    const QCommandLineOption demo("demo", "connect to the built-in simulated board");
    const QCommandLineOption scenario("scenario", "the simulated board's scenario", "NAME",
                                      "tumble");
    const QCommandLineOption rate("rate", "the simulated board's rate [Hz]", "HZ", "200");
    const QCommandLineOption screenshot("screenshot", "save the window as a PNG before quitting",
                                        "FILE");
    const QCommandLineOption quit_after("quit-after", "quit after S seconds", "S");
    const QCommandLineOption plots("plots", "the plots in front: attitude or sensors", "WHICH",
                                   "attitude");
    cli.addOptions({demo, scenario, rate, screenshot, quit_after, plots});
    cli.process(app);

    imuwb::device::LiveSession session;
    imuwb::views::MainWindow window(session);
    window.showPlots(cli.value(plots));
    window.show();

    QProcess board;
    if (cli.isSet(demo)) {
        const QString program =
            QDir(QApplication::applicationDirPath()).filePath("imu-workbench-cli");
        board.start(program, {"board", "--protocol", "native", "--scenario", cli.value(scenario),
                              "--rate", cli.value(rate)});
        if (!board.waitForReadyRead(10000)) {
            std::fprintf(stderr, "imu-workbench: the simulated board did not start (%s)\n",
                         program.toStdString().c_str());
            return 1;
        }
        const QString pty = QString::fromUtf8(board.readLine()).trimmed();
        window.connectTo(pty, "native");
    }
    QTimer::singleShot(0, &app, [&] {
        std::fprintf(stderr, "imu-workbench: first frame after %lld ms\n",
                     static_cast<long long>(started.elapsed()));
    });
    if (cli.isSet(quit_after)) {
        QTimer::singleShot(static_cast<int>(cli.value(quit_after).toDouble() * 1000.0), &app, [&] {
            if (cli.isSet(screenshot)) {
                const QPixmap shot = window.grab();
                if (!shot.save(cli.value(screenshot)))
                    std::fprintf(stderr, "imu-workbench: cannot write %s\n",
                                 cli.value(screenshot).toStdString().c_str());
            }
            std::fprintf(stderr, "imu-workbench: %llu samples shown\n",
                         static_cast<unsigned long long>(window.samplesShown()));
            window.close();
            app.quit();
        });
    }
    const int code = app.exec();
    if (board.state() != QProcess::NotRunning) {
        board.terminate();
        board.waitForFinished(3000);
    }
    return code;
}
