// SPDX-License-Identifier: GPL-3.0-or-later
// imu-workbench: the GUI. With --demo it starts the simulated board (imu-workbench-cli board,
// on a pseudo-terminal) and connects to it; --open replays a file; --screenshot and
// --quit-after are for docs and tests.
#include <QApplication>
#include <QCommandLineParser>
#include <QDir>
#include <QElapsedTimer>
#include <QScreen>
#include <QTimer>
#include <algorithm>
#include <cstdio>
#include <cstring>

#include <memory>
#include <optional>
#include <vector>

#include "event_timing.h"
#include "imuwb/device/demo_board.h"
#include "imuwb/device/live_session.h"
#include "imuwb/device/reference_device.h"
#include "imuwb/device/replay_session.h"
#include "imuwb/protocol/decoder.h"
#include "imuwb/views/attitude_plots.h"
#include "imuwb/views/attitude_view.h"
#include "imuwb/views/calibration_wizard.h"
#include "imuwb/views/filter_panel.h"
#include "imuwb/views/main_window.h"
#include "imuwb/views/reference_panel.h"
#include "imuwb/views/replay_bar.h"
#include "imuwb/views/vtk_view.h"

namespace {
// A number option's value within [lo, hi]; nullopt, having said so in the option's own name
// and range, when it is not a number or outside (the simulated board's own words named its
// options, not these).
std::optional<double> numberOption(const QCommandLineParser& cli, const QCommandLineOption& o,
                                   double lo, double hi, const char* unit) {
    bool ok = false;
    const double x = cli.value(o).toDouble(&ok);
    if (ok && x >= lo && x <= hi) return x;
    std::fprintf(stderr, "imu-workbench: --%s %s is %s %g..%g%s%s\n",
                 o.names().front().toStdString().c_str(), cli.value(o).toStdString().c_str(),
                 ok ? "outside" : "not a number in", lo, hi, *unit ? " " : "", unit);
    return std::nullopt;
}
}  // namespace

int main(int argc, char** argv) {
    QElapsedTimer started;
    started.start();
    // --help and --version print and exit: they need no display (without one QApplication
    // would abort before the parser runs).
    for (int i = 1; i < argc; ++i)
        if (!std::strcmp(argv[i], "--help") || !std::strcmp(argv[i], "-h") ||
            !std::strcmp(argv[i], "--help-all") || !std::strcmp(argv[i], "--version"))
            qputenv("QT_QPA_PLATFORM", "offscreen");
    imuwb::views::VtkView::configureDefaultSurfaceFormat();
    EventTimingApplication app(argc, argv);
    QApplication::setOrganizationName("imu-workbench");
    QApplication::setApplicationName("imu-workbench");
    qRegisterMetaType<imuwb::device::LiveBatch>();

    QCommandLineParser cli;
    cli.setApplicationDescription("IMU Workbench: calibration and live attitude for IMU boards");
    const QCommandLineOption help = cli.addHelpOption();
    const QCommandLineOption demo("demo", "connect to the built-in simulated board");
    const QCommandLineOption scenario("scenario", "the simulated board's scenario", "NAME",
                                      "workbench-demo");
    const QCommandLineOption sensor(
        "sensor", "the simulated board's sensors: raw (to calibrate), calibrated or ideal", "NAME",
        "raw");
    const QCommandLineOption board_speed(
        "board-speed", "the simulated board plays its scenario this many times faster, 0.01..100",
        "F", "1");
    const QCommandLineOption open("open", "replay a file (.raw .csv .mat .ulg .bin .tlog)", "FILE");
    const QCommandLineOption play("play", "start the replay at once");
    const QCommandLineOption seek(
        "seek", "move the replay's playhead to S seconds from its start (0 to its length)", "S");
    const QCommandLineOption wizard("wizard", "open the calibration wizard at STEP (1-5)", "STEP");
    const QCommandLineOption compare("compare", "run a second filter beside the main one", "NAME");
    const QCommandLineOption calibration("calibration", "correct the samples with a profile",
                                         "PROFILE.json");
    const QCommandLineOption rate("rate", "the simulated board's rate, 1..1000 Hz", "HZ", "200");
    const QCommandLineOption screenshot("screenshot", "save the window as a PNG before quitting",
                                        "FILE");
    const QCommandLineOption quit_after("quit-after", "quit after S seconds, 0..86400", "S");
    const QCommandLineOption plots("plots", "the plots in front: attitude or sensors", "WHICH",
                                   "attitude");
    const QCommandLineOption measure(
        "measure", "write frame times and event-loop latency (JSON) when quitting", "FILE");
    const QCommandLineOption reference_device(
        "reference-device",
        "with --demo: a simulated reference device on a second port, vectornav, xsens, ximu3, "
        "mavlink "
        "or "
        "native (the paper's experiment 1; the scenario defaults to align-wiggle and the sensors "
        "to calibrated)",
        "NAME");
    const QCommandLineOption port(
        "port", "connect to the board on this serial port (or pseudo-terminal) at start", "PATH");
    const QCommandLineOption protocol(
        "protocol", "with --port: the board's format, auto (detected) or a decoder's name", "NAME",
        "auto");
    const QCommandLineOption baud(
        "baud",
        QString("with --port: the line's speed, %1..%2 bit/s (default: the Connection panel's, "
                "921600 at first; MotionCal's boards run at 115200)")
            .arg(imuwb::device::kMinBaud_bps)
            .arg(imuwb::device::kMaxBaud_bps),
        "BPS");
    const QCommandLineOption window_size(
        "window-size", "the window's size in pixels, 640x480 to 7680x4320 (docs, tests)", "WxH");
    cli.addOptions({demo,
                    scenario,
                    sensor,
                    board_speed,
                    rate,
                    screenshot,
                    quit_after,
                    plots,
                    measure,
                    open,
                    play,
                    seek,
                    wizard,
                    compare,
                    calibration,
                    window_size,
                    reference_device,
                    port,
                    protocol,
                    baud});
    // An unknown option or a missing value is refused as every other bad option is, exit 2
    // (QCommandLineParser::process exits 1).
    if (!cli.parse(app.arguments())) {
        std::fprintf(stderr, "imu-workbench: %s (--help lists the options)\n",
                     cli.errorText().toStdString().c_str());
        return 2;
    }
    if (cli.isSet(help)) cli.showHelp(0);

    imuwb::device::LiveSession session;
    imuwb::device::ReplaySession replay;
    imuwb::views::MainWindow window(session, replay);
    if (cli.isSet(compare)) window.filterPanel()->setFilter(1, cli.value(compare));
    window.setUnattended(cli.isSet(quit_after) || cli.isSet(screenshot));
    double quit_after_s = 0.0;
    if (cli.isSet(quit_after)) {
        const auto s = numberOption(cli, quit_after, 0.0, 86400.0, "s");
        if (!s) return 2;
        quit_after_s = *s;
    }
    // The simulated board's ranges (imu-workbench-cli board --rate, --speed).
    using imuwb::device::kBoardMaxRate_hz, imuwb::device::kBoardMinRate_hz,
        imuwb::device::kBoardMaxSpeed, imuwb::device::kBoardMinSpeed;
    if (cli.isSet(demo) && (!numberOption(cli, rate, kBoardMinRate_hz, kBoardMaxRate_hz, "Hz") ||
                            !numberOption(cli, board_speed, kBoardMinSpeed, kBoardMaxSpeed, "")))
        return 2;
    if (cli.isSet(reference_device) && !cli.isSet(demo)) {
        std::fprintf(stderr,
                     "imu-workbench: --reference-device needs --demo (a real reference device is "
                     "connected in the Reference device panel)\n");
        return 2;
    }
    // They move a replay: without one they were ignored without a word.
    for (const QCommandLineOption* replay_option : {&seek, &play}) {
        if (cli.isSet(*replay_option) && !cli.isSet(open)) {
            std::fprintf(stderr, "imu-workbench: --%s needs --open FILE (it moves a replay)\n",
                         replay_option->names().first().toStdString().c_str());
            return 2;
        }
    }
    if (cli.isSet(port) && cli.isSet(demo)) {
        std::fprintf(stderr,
                     "imu-workbench: give --port and --demo apart (the demo is a board of its "
                     "own)\n");
        return 2;
    }
    std::optional<qint32> baud_bps;
    if (cli.isSet(baud)) {
        if (!cli.isSet(port)) {
            std::fprintf(stderr, "imu-workbench: --baud needs --port PATH (the line it sets)\n");
            return 2;
        }
        bool ok = false;
        const qint64 b = cli.value(baud).toLongLong(&ok);
        if (!ok || b < imuwb::device::kMinBaud_bps || b > imuwb::device::kMaxBaud_bps) {
            std::fprintf(stderr, "imu-workbench: --baud %s is %s %d..%d bit/s\n",
                         cli.value(baud).toStdString().c_str(),
                         ok ? "outside" : "not a whole number in", imuwb::device::kMinBaud_bps,
                         imuwb::device::kMaxBaud_bps);
            return 2;
        }
        baud_bps = static_cast<qint32>(b);
    }
    if (!imuwb::protocol::isProtocolChoice(cli.value(protocol).toStdString())) {
        std::fprintf(stderr, "imu-workbench: --protocol %s is not one of %s\n",
                     cli.value(protocol).toStdString().c_str(),
                     imuwb::protocol::protocolChoices().c_str());
        return 2;
    }
    int wizard_step = 0;
    if (cli.isSet(wizard)) {
        bool ok = false;
        wizard_step = cli.value(wizard).toInt(&ok);
        if (!ok || wizard_step < 1 || wizard_step > 5) {
            std::fprintf(stderr, "imu-workbench: --wizard %s is outside 1..5 (the step)\n",
                         cli.value(wizard).toStdString().c_str());
            return 2;
        }
    }
    QSize size;
    if (cli.isSet(window_size)) {
        const QStringList wh = cli.value(window_size).split('x');
        bool ok_w = false, ok_h = false;
        if (wh.size() == 2) size = QSize(wh[0].toInt(&ok_w), wh[1].toInt(&ok_h));
        if (!ok_w || !ok_h || size.width() < 640 || size.width() > 7680 || size.height() < 480 ||
            size.height() > 4320) {
            std::fprintf(stderr,
                         "imu-workbench: --window-size %s is not WxH within 640x480 .. "
                         "7680x4320\n",
                         cli.value(window_size).toStdString().c_str());
            return 2;
        }
        window.resize(size);
    }
    if (cli.isSet(calibration) && !window.loadCalibration(cli.value(calibration))) return 1;
    // Measurement for docs/gui.md: the time between drawn frames of the 3-D view, how late a
    // 10 ms timer fires (how long the GUI thread was busy) from the end of start-up on, and
    // the slowest events before and after it.
    constexpr double kStartupSeconds = 2.0;
    std::vector<double> frame_intervals_ms, draw_ms, timer_late_ms;
    QElapsedTimer frame_clock, tick_clock;
    QTimer tick;
    if (cli.isSet(measure)) {
        app.setTiming(true, kStartupSeconds);
        QObject::connect(
            window.attitudeView(), &imuwb::views::VtkView::frameDrawn, &app, [&](double ms) {
                if (frame_clock.isValid() && started.elapsed() > kStartupSeconds * 1000.0)
                    frame_intervals_ms.push_back(frame_clock.nsecsElapsed() * 1e-6);
                frame_clock.restart();
                draw_ms.push_back(ms);
            });
        tick.setTimerType(Qt::PreciseTimer);
        tick.setInterval(10);
        QObject::connect(&tick, &QTimer::timeout, &app, [&] {
            if (tick_clock.isValid())
                timer_late_ms.push_back(std::max(0.0, tick_clock.nsecsElapsed() * 1e-6 - 10.0));
            tick_clock.restart();
        });
        QTimer::singleShot(static_cast<int>(kStartupSeconds * 1000), &app, [&] { tick.start(); });
    }
    window.showPlots(cli.value(plots));
    window.show();

    imuwb::device::DemoBoard board;
    if (cli.isSet(demo)) {
        const bool with_reference = cli.isSet(reference_device);
        QStringList board_args{
            "--protocol",
            "native",
            "--scenario",
            with_reference && !cli.isSet(scenario) ? QString("align-wiggle") : cli.value(scenario),
            "--sensor",
            with_reference && !cli.isSet(sensor) ? QString("calibrated") : cli.value(sensor),
            "--rate",
            cli.value(rate),
            "--speed",
            cli.value(board_speed)};
        if (with_reference) board_args << "--reference-device" << cli.value(reference_device);
        const QString pty = board.start(
            QDir(QApplication::applicationDirPath()).filePath("imu-workbench-cli"), board_args);
        if (pty.isEmpty()) {
            std::fprintf(stderr, "imu-workbench: %s\n", board.error().toStdString().c_str());
            return 1;
        }
        window.setDemoBoard(&board);
        if (with_reference)
            window.referencePanel()->connectTo(board.referencePty(), cli.value(reference_device));
        window.connectTo(pty, "native");
    }
    if (cli.isSet(port)) window.connectTo(cli.value(port), cli.value(protocol), baud_bps);
    if (cli.isSet(open)) {
        QString error;
        if (!window.replayBar()->open(cli.value(open), &error)) {
            std::fprintf(stderr, "imu-workbench: %s\n", error.toStdString().c_str());
            if (window.unattended()) return 1;
            // A person started it: the window stays, with the reason in front of it.
            QTimer::singleShot(0, &window, [&window, error] { window.warn("Open", error); });
        } else {
            if (cli.isSet(seek)) {
                const auto s =
                    numberOption(cli, seek, 0.0, replay.endSeconds() - replay.startSeconds(), "s");
                if (!s) return 2;
                replay.seek(replay.startSeconds() + *s);
            }
            if (cli.isSet(play)) replay.play();
        }
    }
    if (cli.isSet(wizard)) {
        auto* w = window.showCalibrationWizard();
        if (size.isValid()) w->resize(size);
        w->setStep(static_cast<imuwb::views::CalibrationWizard::Step>(wizard_step - 1));
    }
    QTimer::singleShot(0, &app, [&] {
        std::fprintf(stderr, "imu-workbench: first frame after %lld ms\n",
                     static_cast<long long>(started.elapsed()));
    });
    if (cli.isSet(quit_after)) {
        QTimer::singleShot(static_cast<int>(quit_after_s * 1000.0), &app, [&] {
            if (cli.isSet(screenshot)) {
                // The wizard is a window of its own: it is what the screenshot shows when open.
                QWidget* shown = cli.isSet(wizard)
                                     ? static_cast<QWidget*>(window.showCalibrationWizard())
                                     : &window;
                const QPixmap shot = shown->grab();
                if (!shot.save(cli.value(screenshot)))
                    std::fprintf(stderr, "imu-workbench: cannot write %s\n",
                                 cli.value(screenshot).toStdString().c_str());
            }
            std::fprintf(stderr, "imu-workbench: %llu samples shown\n",
                         static_cast<unsigned long long>(window.samplesShown()));
            if (window.referenceDevice()->isOpen()) {
                std::fprintf(stderr, "imu-workbench: reference device %s\n",
                             window.referencePanel()->alignmentText().toStdString().c_str());
                if (const auto rmse = window.plots()->windowRmseDeg())
                    std::fprintf(stderr,
                                 "imu-workbench: RMSE against the aligned reference over the "
                                 "plots' window: %.3f deg\n",
                                 *rmse);
            }
            if (cli.isSet(measure)) {
                auto quantile = [](std::vector<double> v, double q) {
                    if (v.empty()) return 0.0;
                    std::sort(v.begin(), v.end());
                    return v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1))];
                };
                const auto stats = session.statistics();
                const double seconds = quit_after_s;
                std::FILE* f = std::fopen(cli.value(measure).toStdString().c_str(), "w");
                if (f) {
                    std::fprintf(
                        f,
                        "{\"seconds\": %.1f, \"samples_shown\": %llu, \"samples_lost\": %llu, "
                        "\"rejected_frames\": %llu, \"frames\": %zu, \"fps\": %.1f, "
                        "\"frame_interval_ms_after_startup\": {\"median\": %.2f, \"p99\": %.2f, "
                        "\"max\": %.2f}, "
                        "\"draw_ms\": {\"median\": %.2f, \"p99\": %.2f}, "
                        "\"gui_thread_busy_ms_after_startup\": {\"median\": %.2f, \"p99\": %.2f, "
                        "\"max\": "
                        "%.2f},\n \"slowest_events\": [",
                        seconds, static_cast<unsigned long long>(window.samplesShown()),
                        static_cast<unsigned long long>(stats.samples_lost),
                        static_cast<unsigned long long>(stats.rejected_frames), draw_ms.size(),
                        static_cast<double>(draw_ms.size()) / seconds,
                        quantile(frame_intervals_ms, 0.5), quantile(frame_intervals_ms, 0.99),
                        quantile(frame_intervals_ms, 1.0), quantile(draw_ms, 0.5),
                        quantile(draw_ms, 0.99), quantile(timer_late_ms, 0.5),
                        quantile(timer_late_ms, 0.99), quantile(timer_late_ms, 1.0));
                    auto events = [f](const std::vector<SlowEvent>& slow) {
                        for (std::size_t i = 0; i < slow.size(); ++i)
                            std::fprintf(f,
                                         "%s\n  {\"ms\": %.1f, \"at_s\": %.2f, \"event\": "
                                         "\"%s\", \"receiver\": \"%s\"}",
                                         i ? "," : "", slow[i].ms, slow[i].at_s,
                                         slow[i].event.c_str(), slow[i].receiver.c_str());
                    };
                    events(app.slowest());
                    std::fprintf(f, "],\n \"slowest_startup_events\": [");
                    events(app.slowestAtStartup());
                    std::fprintf(f, "],\n \"events_timed\": {\"startup\": %ld, \"steady\": %ld}}\n",
                                 app.timedAtStartup(), app.timedSteady());
                    std::fclose(f);
                }
            }
            window.close();
            app.quit();
        });
    }
    return app.exec();  // ~DemoBoard ends the simulated board
}
