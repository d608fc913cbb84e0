// SPDX-License-Identifier: GPL-3.0-or-later
#include "imuwb/views/main_window.h"

#include <cstdio>

#include <QCloseEvent>
#include <QComboBox>
#include <QDateTime>
#include <QDir>
#include <QDockWidget>
#include <QDoubleSpinBox>
#include <QFileDialog>
#include <QFileInfo>
#include <QFormLayout>
#include <QHBoxLayout>
#include <QLabel>
#include <QLineEdit>
#include <QMenuBar>
#include <QMessageBox>
#include <QPushButton>
#include <QSerialPortInfo>
#include <QSettings>
#include <QShortcut>
#include <QSpinBox>
#include <QSplitter>
#include <QStandardPaths>
#include <QStatusBar>
#include <QTabWidget>
#include <QToolBar>
#include <QVBoxLayout>

#include "imuwb/device/bench_connections.h"
#include "imuwb/device/demo_board.h"
#include "imuwb/device/live_session.h"
#include "imuwb/device/recorder.h"
#include "imuwb/device/reference_device.h"
#include "imuwb/device/replay_session.h"
#include "imuwb/io/calibration_json.h"
#include "imuwb/views/attitude_plots.h"
#include "imuwb/views/attitude_view.h"
#include "imuwb/views/bench_panel.h"
#include "imuwb/views/boards_window.h"
#include "imuwb/views/calibration_wizard.h"
#include "imuwb/views/filter_panel.h"
#include "imuwb/views/reference_panel.h"
#include "imuwb/views/replay_bar.h"
#include "imuwb/views/sensor_plots.h"

namespace imuwb::views {

MainWindow::MainWindow(device::LiveSession& session, device::ReplaySession& replay, QWidget* parent)
    : QMainWindow(parent), session_(session), replay_(replay) {
    setWindowTitle("IMU Workbench");
    setObjectName("MainWindow");
    auto* split = split_ = new QSplitter(Qt::Vertical, this);
    split->setObjectName("attitudeSplit");
    view_ = new AttitudeView(AttitudeView::defaultModelPath(), split);
    view_->setToolTip(
        "the estimate (solid) and the reference (ghost); drag to orbit, wheel to zoom");
    auto* tabs = tabs_ = new QTabWidget(split);
    plots_ = new AttitudePlots(tabs);
    sensors_ = new SensorPlots(tabs);
    tabs->addTab(plots_, "Attitude");
    tabs->addTab(sensors_, "Sensors");
    tabs->setTabToolTip(0, "roll, pitch, yaw of the estimate against the reference, and the error");
    tabs->setTabToolTip(1, "accelerometer, gyro and magnetometer as the filter sees them");
    split->addWidget(view_);
    split->addWidget(tabs);
    split->setStretchFactor(0, 3);
    split->setStretchFactor(1, 2);
    split->setSizes({460, 340});
    setCentralWidget(split);
    buildConnectionPanel();
    buildReferencePanel();
    auto* reference_dock = findChild<QDockWidget*>("referenceDock");
    buildBenchPanel(reference_dock);
    state_ = new QLabel("not connected", this);
    statusBar()->addWidget(state_, 1);
    calibration_ = new QLabel(this);
    calibration_->setToolTip(
        "the calibration profile that corrects the samples before the filters");
    statusBar()->addPermanentWidget(calibration_);

    auto* filters_dock = new QDockWidget("Filters", this);
    filters_dock->setObjectName("filterDock");
    filter_panel_ = new FilterPanel({&session_.filters(), &replay_.filters()}, filters_dock);
    filters_dock->setWidget(filter_panel_);
    showCalibrationState("none");
    addDockWidget(Qt::LeftDockWidgetArea, filters_dock);
    // Stacked under the connection and the reference, the parameter table kept two rows at
    // 1500 x 950 (a five-row minimum made the window 1023 px high, more than a laptop's
    // screen); tabbed with the reference and the bench, which are set up once, it has the
    // column's height. The filters are in front.
    tabifyDockWidget(reference_dock, filters_dock);
    filters_dock->raise();
    {
        QSettings settings;
        try {
            filter_panel_->setFilter(0, settings.value("filter/name", "robust").toString());
            filter_panel_->setFilter(1, settings.value("filter/comparison", "").toString());
        } catch (const std::exception&) {
            filter_panel_->setFilter(0, "robust");  // a name from an older version
        }
    }
    connect(filter_panel_, &FilterPanel::changed, this, &MainWindow::filtersChanged);
    filtersChanged();

    auto* replay_tools = new QToolBar("Replay", this);
    replay_tools->setObjectName("replayToolBar");
    replay_bar_ = new ReplayBar(replay_, replay_tools);
    replay_tools->addWidget(replay_bar_);
    addToolBar(Qt::BottomToolBarArea, replay_tools);
    connect(replay_bar_, &ReplayBar::opened, this, [this](const QString& path) {
        if (session_.isOpen()) toggleConnection();
        state_->setText(
            QString("replaying %1 (reference: %2)")
                .arg(path, replay_.referenceDescription().empty()
                               ? QString("none")
                               : QString::fromStdString(replay_.referenceDescription())));
    });
    connect(&replay_, &device::ReplaySession::restarted, this, [this] {
        plots_->clear();
        sensors_->clear();
    });
    connect(&replay_, &device::ReplaySession::batch, this, &MainWindow::onBatch);
    buildMenus();

    // Live batches pass the reference device, which fills in its aligned attitude (at once when
    // no reference is connected).
    connect(&session_, &device::LiveSession::batch, reference_,
            &device::ReferenceDevice::boardBatch);
    connect(reference_, &device::ReferenceDevice::joined, this, &MainWindow::onBatch);
    connect(&session_, &device::LiveSession::connectionChanged, this,
            [this](bool up, const QString& why) {
                // A new connection's session time starts again at 0: the plots go on after
                // the old history, which stays until the user clears it (View > Clear plots).
                ever_connected_ = ever_connected_ || up;
                if (!up && !session_.isOpen()) {  // closed: by the user, or after a failed open
                    connect_->setText("Connect");
                    if (!state_->text().startsWith("not connected"))
                        state_->setText("not connected");
                    return;
                }
                if (!up && !ever_connected_) {
                    // It never opened: not "connected, retrying", but not connected, and why.
                    // Closed from the event loop, not inside the link's own signal.
                    connect_->setText("Connect");
                    state_->setText("not connected: " + why);
                    QTimer::singleShot(0, this, [this, why] {
                        if (!ever_connected_) session_.close();
                        warn("Connection", why);
                    });
                    return;
                }
                state_->setText(up ? "connected to " + port_->currentText()
                                   : "disconnected" + (why.isEmpty() ? "" : ": " + why) +
                                         (session_.isOpen() ? "; retrying every second" : ""));
                connect_->setText(session_.isOpen() ? "Disconnect" : "Connect");
            });
    connect(&session_, &device::LiveSession::recordingFailed, this, [this](const QString& why) {
        record_->setText("Record");
        recording_->setText("recording stopped: " + why);
        warn("Recording", why);
    });
    stats_timer_.setInterval(500);
    connect(&stats_timer_, &QTimer::timeout, this, &MainWindow::updateStatistics);
    stats_timer_.start();
    // The plots' window length and pause, in the tabs' corner.
    auto* corner = new QWidget(tabs);
    auto* corner_layout = new QHBoxLayout(corner);
    corner_layout->setContentsMargins(0, 0, 4, 0);
    auto* window_length = window_length_ = new QDoubleSpinBox(corner);
    window_length->setRange(1.0, 600.0);
    window_length->setDecimals(0);
    window_length->setSuffix(" s");
    window_length->setToolTip("the plots' time window [s]");
    auto* pause = new QPushButton("Pause", corner);
    pause->setCheckable(true);
    pause->setToolTip("freeze the plots (Space); drag and wheel then pan and zoom");
    auto* fixed_angles = fixed_angles_ = new QPushButton("±180°", corner);
    fixed_angles->setCheckable(true);
    fixed_angles->setToolTip("the angle plot at a fixed ±180°; off: zoomed to the angles shown");
    connect(fixed_angles, &QPushButton::toggled, this,
            [this](bool fixed) { plots_->setAngleRangeFixed(fixed); });
    corner_layout->addWidget(fixed_angles);
    // The ±180° axis is the angle plot's: not offered while the sensor plots are in front.
    connect(tabs, &QTabWidget::currentChanged, fixed_angles,
            [fixed_angles](int index) { fixed_angles->setVisible(index == 0); });
    auto* export_plots = new QPushButton("Export...", corner);
    export_plots->setToolTip(
        "the plots in front as a PNG picture, as SVG vectors, and their data in the window as "
        "CSV");
    connect(export_plots, &QPushButton::clicked, this, [this, tabs] {
        QString path = QFileDialog::getSaveFileName(this, "Export the plots", "plots.png",
                                                    "PNG, SVG and CSV (*.png *.svg *.csv)");
        if (path.isEmpty()) return;
        for (const char* ext : {".png", ".svg", ".csv"})
            if (path.endsWith(ext, Qt::CaseInsensitive)) path.chop(4);
        const QString error =
            tabs->currentIndex() == 1 ? sensors_->exportWindow(path) : plots_->exportWindow(path);
        if (error.isEmpty())
            statusBar()->showMessage("exported " + path + ".png, .svg and .csv", 5000);
        else
            warn("Export", error);
    });
    corner_layout->addWidget(export_plots);
    corner_layout->addWidget(new QLabel("window", corner));
    corner_layout->addWidget(window_length);
    corner_layout->addWidget(pause);
    tabs->setCornerWidget(corner, Qt::TopRightCorner);
    connect(window_length, &QDoubleSpinBox::valueChanged, this, [this](double v) {
        plots_->setWindowSeconds(v);
        sensors_->setWindowSeconds(v);
        QSettings().setValue("plots/window_s", v);
    });
    window_length->setValue(QSettings().value("plots/window_s", 20.0).toDouble());
    connect(pause, &QPushButton::toggled, this, [this, pause](bool paused) {
        pause->setText(paused ? "Resume" : "Pause");  // what a press does now
        plots_->setPaused(paused);
        sensors_->setPaused(paused);
    });
    auto* pause_key = new QShortcut(QKeySequence(Qt::Key_Space), this);
    pause_key->setWhatsThis("pause or resume the plots");
    connect(pause_key, &QShortcut::activated, pause, &QPushButton::toggle);

    QSettings settings;
    restoreGeometry(settings.value("window/geometry").toByteArray());
    restoreState(settings.value("window/state").toByteArray());
    if (!settings.value("window/geometry").isValid()) resize(1200, 800);
}

MainWindow::~MainWindow() {
    // Before the plots go: it may still hand them the batches it held.
    delete reference_;
    reference_ = nullptr;
    // The bench's wizards read the bench's sessions: the panel (and they) first.
    delete bench_panel_;
    bench_panel_ = nullptr;
}

void MainWindow::buildConnectionPanel() {
    auto* dock = new QDockWidget("Connection", this);
    dock->setObjectName("connectionDock");
    auto* panel = new QWidget(dock);
    auto* form = new QFormLayout(panel);
    QSettings settings;
    port_ = new QComboBox(panel);
    port_->setEditable(true);
    port_->setToolTip("a listed serial port, or type a path (pseudo-terminals are not listed)");
    refreshPorts();
    port_->setCurrentText(settings.value("link/port", port_->currentText()).toString());
    // Editable: boards run at rates off any list (250000, 500000, 1000000, 2000000).
    baud_ = new QComboBox(panel);
    baud_->setEditable(true);
    for (const int b : {9600, 57600, 115200, 230400, 460800, 921600})
        baud_->addItem(QString::number(b));
    baud_->setCurrentText(settings.value("link/baud", "921600").toString());
    baud_->setToolTip(QString("baud rate [bit/s], %1..%2; MotionCal's boards run at 115200")
                          .arg(device::kMinBaud_bps)
                          .arg(device::kMaxBaud_bps));
    protocol_ = new QComboBox(panel);
    protocol_->addItems(
        {"auto", "native", "mavlink", "motioncal", "ascii", "vectornav", "xsens", "ximu3"});
    protocol_->setCurrentText(settings.value("link/protocol", "auto").toString());
    protocol_->setToolTip("auto: detected from the first bytes");
    board_rotation_ = new QComboBox(panel);
    board_rotation_->setEditable(true);
    board_rotation_->addItem("none");
    for (const std::string& spec : calib::namedBoardRotations("px4"))
        if (spec != "px4:0")
            board_rotation_->addItem(QString::fromStdString(
                spec + "  (" + calib::parseBoardRotation(spec).description + ")"));
    for (const char* spec : {"ardupilot:38", "ardupilot:41"})
        board_rotation_->addItem(
            QString(spec) + "  (" +
            QString::fromStdString(calib::parseBoardRotation(spec).description) + ")");
    board_rotation_->setToolTip(
        "how the sensor sits on the board, turned into body axes (front, right, down) before "
        "recording, calibration and the filters: PX4's SENS_BOARD_ROT (px4:N), ArduPilot's "
        "AHRS_ORIENTATION (ardupilot:N, the same up to 40), or type rpy:ROLL,PITCH,YAW [deg] or "
        "matrix:9 numbers. A Z-up MotionCal board is px4:8 (roll 180)");
    board_rotation_->setCurrentText(settings.value("link/board_rotation", "none").toString());
    applyBoardRotation(board_rotation_->currentText());
    connect(board_rotation_, &QComboBox::textActivated, this, &MainWindow::applyBoardRotation);
    mavlink_system_ = new QSpinBox(panel);
    mavlink_system_->setRange(0, 255);
    mavlink_system_->setSpecialValueText("first with IMU data");
    mavlink_system_->setValue(settings.value("link/mavlink_system", 0).toInt());
    mavlink_system_->setToolTip(
        "MAVLink: the vehicle (system id 1..255) whose IMU is the session's when several share "
        "the link (an autopilot and a companion, two vehicles on one radio); the others are "
        "listed under Source");
    mavlink_key_ = new QLineEdit(panel);
    mavlink_key_->setEchoMode(QLineEdit::Password);
    mavlink_key_->setPlaceholderText("signing key: 64 hex digits");
    mavlink_key_->setToolTip(
        "MAVLink 2 signing: with the 32-byte key (64 hex digits; QGroundControl and Mission "
        "Planner make it as SHA-256 of the passphrase) only frames signed with it are taken. "
        "Empty: signatures are not checked, and signed frames are counted as unverified. Not "
        "saved.");
    connect_ = new QPushButton("Connect", panel);
    connect_->setShortcut(QKeySequence("Ctrl+K"));
    connect_->setToolTip("connect or disconnect (Ctrl+K)");
    connect(connect_, &QPushButton::clicked, this, &MainWindow::toggleConnection);
    record_ = new QPushButton("Record", panel);
    record_->setShortcut(QKeySequence("Ctrl+R"));
    record_->setToolTip("record the raw bytes and the decoded session (Ctrl+R)");
    connect(record_, &QPushButton::clicked, this, &MainWindow::toggleRecording);
    rate_ = new QLabel("-", panel);
    rate_->setToolTip("decoded samples per second and bytes per second");
    lost_ = new QLabel("-", panel);
    lost_->setToolTip("samples lost: gaps in the board's sequence numbers");
    rejected_ = new QLabel("-", panel);
    rejected_->setToolTip("frames rejected: bad checksum, bad length, garbage");
    recording_ = new QLabel("not recording", panel);
    recording_->setWordWrap(true);
    auto* folder = new QPushButton("Folder...", panel);
    folder->setToolTip("where Record writes; now " + recordingFolder());
    connect(folder, &QPushButton::clicked, this, [this, folder] {
        const QString chosen =
            QFileDialog::getExistingDirectory(this, "Recording folder", recordingFolder());
        if (chosen.isEmpty()) return;
        setRecordingFolder(chosen);
        folder->setToolTip("where Record writes; now " + chosen);
    });
    source_ = new QLabel("-", panel);
    source_->setWordWrap(true);
    source_->setToolTip("the source the decoder chose, and what else it saw on the link");
    form->addRow("Port", port_);
    form->addRow("Baud", baud_);
    form->addRow("Protocol", protocol_);
    form->addRow("Board rotation", board_rotation_);
    form->addRow("MAVLink system", mavlink_system_);
    form->addRow("MAVLink key", mavlink_key_);
    form->addRow(connect_);
    form->addRow("Rate", rate_);
    form->addRow("Lost", lost_);
    form->addRow("Rejected", rejected_);
    form->addRow("Source", source_);
    auto* record_row = new QHBoxLayout;
    record_row->addWidget(record_, 1);
    record_row->addWidget(folder);
    form->addRow(record_row);
    form->addRow(recording_);
    dock->setWidget(panel);
    addDockWidget(Qt::LeftDockWidgetArea, dock);
}

void MainWindow::buildReferencePanel() {
    reference_ = new device::ReferenceDevice(this);
    auto* dock = new QDockWidget("Reference device", this);
    dock->setObjectName("referenceDock");
    reference_panel_ = new ReferencePanel(*reference_, dock);
    dock->setWidget(reference_panel_);
    addDockWidget(Qt::LeftDockWidgetArea, dock);
    // The plots name what they compare with: the aligned reference, or nothing until then.
    connect(reference_, &device::ReferenceDevice::alignmentChanged, this, [this] {
        if (reference_->isOpen() && reference_->alignment())
            statusBar()->showMessage("reference: " + reference_->port() +
                                     ", aligned into the board's frames");
    });
}

void MainWindow::buildBenchPanel(QDockWidget* beside) {
    bench_ = new device::BenchConnections(this);
    auto* dock = new QDockWidget("Bench", this);
    dock->setObjectName("benchDock");
    bench_panel_ = new BenchPanel(
        *bench_, [this] { return recordingFolder(); }, dock);
    dock->setWidget(bench_panel_);
    addDockWidget(Qt::LeftDockWidgetArea, dock);
    if (beside) tabifyDockWidget(beside, dock);
    if (beside) beside->raise();
    connect(bench_panel_, &BenchPanel::referenceRequested, this,
            [this, beside](const QString& port, const QString& protocol) {
                reference_panel_->connectTo(port, protocol);
                if (beside) beside->raise();
            });
}

void MainWindow::applyBoardRotation(const QString& text) {
    const std::string spec = text.section(' ', 0, 0).trimmed().toStdString();
    try {
        session_.setBoardRotation(calib::parseBoardRotation(spec));
    } catch (const std::invalid_argument& e) {
        warn("Board rotation", e.what());
        board_rotation_->setCurrentText(QString::fromStdString(session_.boardRotation().spec));
        return;
    }
    QSettings().setValue("link/board_rotation", QString::fromStdString(spec));
}

void MainWindow::showPlots(const QString& which) {
    tabs_->setCurrentIndex(which == "sensors" ? 1 : 0);
}

void MainWindow::refreshPorts() {
    const QString typed = port_->currentText();
    port_->clear();
    for (const QSerialPortInfo& p : QSerialPortInfo::availablePorts())
        port_->addItem(p.systemLocation());
    port_->setCurrentText(typed);
}

void MainWindow::connectTo(const QString& port, const QString& protocol,
                           std::optional<qint32> baud_bps) {
    port_->setCurrentText(port);
    protocol_->setCurrentText(protocol);
    if (baud_bps) baud_->setCurrentText(QString::number(*baud_bps));
    if (session_.isOpen()) session_.close();
    toggleConnection();
}

void MainWindow::toggleConnection() {
    if (session_.isOpen()) {
        session_.close();
        connect_->setText("Connect");
        return;
    }
    device::SerialSettings s;
    s.port = port_->currentText();
    bool baud_ok = false;
    s.baud = baud_->currentText().trimmed().toInt(&baud_ok);
    if (!baud_ok) {
        warn("Connection", QString("baud: '%1' is not a whole number in %2..%3 bit/s")
                               .arg(baud_->currentText())
                               .arg(device::kMinBaud_bps)
                               .arg(device::kMaxBaud_bps));
        return;
    }
    replay_.close();
    protocol::DecoderOptions options;
    if (mavlink_system_->value() > 0) options.mavlink_system = mavlink_system_->value();
    options.mavlink_key = mavlink_key_->text().trimmed().toStdString();
    try {
        session_.open(s, protocol_->currentText().toStdString(), options);
    } catch (const std::exception& e) {
        warn("Connection", e.what());
        return;
    }
    QSettings().setValue("link/mavlink_system", mavlink_system_->value());
    ever_connected_ = false;
    connect_->setText("Disconnect");
    state_->setText("connecting to " + s.port + " ...");
}

void MainWindow::toggleRecording() {
    if (session_.recording()) {
        if (!session_.stopRecording()) return;  // recordingFailed has said why
        record_->setText("Record");
        // The name only: a long path would widen the dock and squeeze the 3-D view.
        recording_->setText("saved " + QFileInfo(record_name_).fileName() + ".raw / .csv");
        recording_->setToolTip(record_name_ + ".raw and .csv");
        return;
    }
    const QString dir = recordingFolder();
    if (!QDir().mkpath(dir)) {
        warn("Recording", "cannot create the folder " + dir +
                              " (choose another with Folder... in the Connection panel)");
        return;
    }
    record_name_ = QString::fromStdString(device::unusedRecordingName(
        (dir + "/imu-workbench-" + QDateTime::currentDateTime().toString("yyyyMMdd-HHmmss"))
            .toStdString()));
    try {
        session_.startRecording(record_name_.toStdString());
    } catch (const std::exception& e) {
        warn("Recording", e.what());
        return;
    }
    record_clock_.start();
    record_->setText("Stop recording");
}

QString MainWindow::shortcutsText() const {
    // From the widgets themselves, so the list cannot drift from what the keys do.
    QStringList lines;
    auto add = [&](const QKeySequence& key, QString what) {
        if (key.isEmpty()) return;
        what.remove('&');
        lines << key.toString(QKeySequence::NativeText) + "\t" + what;
    };
    for (const QAction* a : findChildren<QAction*>()) add(a->shortcut(), a->text());
    for (const QPushButton* b : findChildren<QPushButton*>())
        add(b->shortcut(), b->toolTip().isEmpty() ? b->text() : b->toolTip());
    for (const QShortcut* s : findChildren<QShortcut*>()) add(s->key(), s->whatsThis());
    lines.removeDuplicates();
    lines.sort();
    return lines.join('\n');
}

QString MainWindow::aboutText() const {
    return QString(
               "<b>IMU Workbench %1</b><br>Calibration and live attitude for low-cost IMU "
               "boards.<br><br>The estimator is the EKF of Ye, Du and Wang, \"Application "
               "of Attitude Measurement System in Multi-Rotor MAVs\" (2012): the attitude "
               "quaternion and the gyro biases (first-order Gauss-Markov), corrected by the "
               "accelerometer and the magnetometer, with the airframe's kinetic "
               "acceleration as measurement noise.<br><br>Licence: GPL-3.0-or-later. Built "
               "with Qt %2, VTK, Eigen, Ceres Solver and QCustomPlot (GPL).")
        .arg(IMUWB_VERSION, qVersion());
}

QString MainWindow::recordingFolder() const {
    const QString documents = QStandardPaths::writableLocation(QStandardPaths::DocumentsLocation);
    const QString fallback = documents.isEmpty()
                                 ? QStandardPaths::writableLocation(QStandardPaths::AppDataLocation)
                                 : documents + "/imu-workbench";
    return QSettings().value("record/folder", fallback).toString();
}

void MainWindow::setRecordingFolder(const QString& folder) {
    QSettings().setValue("record/folder", folder);
}

bool MainWindow::recording() const { return session_.recording(); }

void MainWindow::onBatch(const device::LiveBatch& b) {
    const bool compared = b.comparison.size() == b.samples.size();
    for (std::size_t i = 0; i < b.samples.size(); ++i) {
        plots_->append(b.samples[i].t_s, b.estimates[i], b.references[i],
                       compared ? std::optional(b.comparison[i]) : std::nullopt);
        sensors_->append(b.samples[i]);
    }
    if (!b.estimates.empty()) {
        view_->setAttitude(b.estimates.back());
        view_->setReference(b.references.back());
    }
    samples_shown_ += b.samples.size();
    filter_panel_->showLearned(b.learned);
}

void MainWindow::filtersChanged() {
    plots_->setFilterNames(filter_panel_->filterName(0), filter_panel_->filterName(1));
    if (replay_.isOpen()) replay_.refilter();
}

void MainWindow::buildMenus() {
    QMenu* file = menuBar()->addMenu("&File");
    QAction* open =
        file->addAction("&Open session to replay...", replay_bar_, &ReplayBar::chooseFile);
    open->setShortcut(QKeySequence::Open);
    file->addAction("Load &calibration profile...", this, [this] {
        const QString path =
            QFileDialog::getOpenFileName(this, "Load calibration profile", {}, "Profile (*.json)");
        if (!path.isEmpty()) loadCalibration(path);
    });
    file->addAction("C&lear calibration", this, [this] {
        session_.filters().setCalibration(std::nullopt);
        replay_.filters().setCalibration(std::nullopt);
        if (replay_.isOpen()) replay_.refilter();
        showCalibrationState("none");
    });
    file->addSeparator();
    QAction* quit = file->addAction("&Quit", this, &QWidget::close);
    quit->setShortcut(QKeySequence::Quit);
    QMenu* tools = menuBar()->addMenu("&Tools");
    QAction* wizard =
        tools->addAction("Calibration &wizard...", this, [this] { showCalibrationWizard(); });
    wizard->setShortcut(QKeySequence("Ctrl+Shift+C"));
    tools->addAction("&Boards...", this, [this] {
        auto* boards = new BoardsWindow({}, this);
        boards->setAttribute(Qt::WA_DeleteOnClose);
        boards->show();
    });
    QMenu* view = menuBar()->addMenu("&View");
    for (QDockWidget* d : findChildren<QDockWidget*>()) view->addAction(d->toggleViewAction());
    for (QToolBar* t : findChildren<QToolBar*>()) view->addAction(t->toggleViewAction());
    view->addSeparator();
    QAction* clear = view->addAction("C&lear plots", this, [this] {
        plots_->clear();
        sensors_->clear();
    });
    clear->setShortcut(QKeySequence("Ctrl+L"));
    layouts_menu_ = view->addMenu("&Layouts");
    rebuildLayoutsMenu();
    QMenu* help = menuBar()->addMenu("&Help");
    QAction* keys = help->addAction("&Keyboard shortcuts", this, [this] {
        QMessageBox::information(this, "Keyboard shortcuts", shortcutsText());
    });
    keys->setShortcut(QKeySequence::HelpContents);
    help->addAction("&Documentation", this, [this] {
        QMessageBox::information(
            this, "Documentation",
            "README.md (getting started, the CLI, file formats) and docs/ beside it: "
            "estimator.md, calibration.md, protocol.md, flight-logs.md, gui.md.\n\n"
            "imu-workbench-cli help lists the commands; imu-workbench-cli COMMAND --help "
            "shows one's options.");
    });
    help->addAction("&About IMU Workbench", this,
                    [this] { QMessageBox::about(this, "About IMU Workbench", aboutText()); });
}

void MainWindow::setDemoBoard(device::DemoBoard* board) {
    demo_board_ = board;
    if (wizard_) wizard_->setDemoBoard(board);
}

CalibrationWizard* MainWindow::showCalibrationWizard() {
    if (!wizard_) {
        wizard_ = new CalibrationWizard(session_, &replay_, this);
        if (demo_board_) wizard_->setDemoBoard(demo_board_);
        connect(wizard_, &CalibrationWizard::profileApplied, this,
                [this](const QString& what) { showCalibrationState(what + " (live stream)"); });
    }
    wizard_->show();
    wizard_->raise();
    return wizard_;
}

bool MainWindow::loadCalibration(const QString& path) {
    try {
        const calib::CalibrationProfile profile = io::readCalibrationProfile(path.toStdString());
        // The profile's sections are in the body axes of its board rotation: the live stream
        // must be turned the same way.
        if (!profile.board_rotation.sensor_to_body.isApprox(session_.boardRotation().sensor_to_body,
                                                            1e-9)) {
            session_.setBoardRotation(profile.board_rotation);
            board_rotation_->setCurrentText(QString::fromStdString(profile.board_rotation.spec));
            QSettings().setValue("link/board_rotation",
                                 QString::fromStdString(profile.board_rotation.spec));
            statusBar()->showMessage(
                "board rotation set to the profile's: " +
                    QString::fromStdString(profile.board_rotation.spec + " (" +
                                           profile.board_rotation.description + ")"),
                8000);
        }
        session_.filters().setCalibration(profile);
        replay_.filters().setCalibration(profile);
    } catch (const std::exception& e) {
        warn("Calibration profile", e.what());
        return false;
    }
    if (replay_.isOpen()) replay_.refilter();
    showCalibrationState(QFileInfo(path).fileName());
    return true;
}

void MainWindow::warn(const QString& title, const QString& text) {
    if (unattended_) {
        std::fprintf(stderr, "imu-workbench: %s: %s\n", title.toStdString().c_str(),
                     text.toStdString().c_str());
        statusBar()->showMessage(title + ": " + text);
        return;
    }
    QMessageBox::warning(this, title, text);
}

void MainWindow::showCalibrationState(const QString& what) {
    calibration_->setText(what == "none" ? QString("calibration: none (Tools > Calibration wizard)")
                                         : "calibration: " + what);
    filter_panel_->calibrationChanged();
}

void MainWindow::updateStatistics() {
    const device::LinkStatistics s = session_.statistics();
    const QString protocol =
        s.protocol.empty() ? QString() : " (" + QString::fromStdString(s.protocol) + ")";
    // A board that stalled while the port stayed open: its last rate stood, "connected".
    if (session_.isOpen() && s.silent_s > 1.0)
        rate_->setText(QString("no data for %1 s%2").arg(s.silent_s, 0, 'f', 1).arg(protocol));
    else
        rate_->setText(QString("%1 /s, %2 kB/s%3")
                           .arg(s.samples_per_s, 0, 'f', 0)
                           .arg(s.bytes_per_s / 1000.0, 0, 'f', 1)
                           .arg(protocol));
    lost_->setText(QString::number(s.samples_lost));
    rejected_->setText(QString::number(s.rejected_frames));
    QString source = s.source.empty() ? QString("-") : QString::fromStdString(s.source);
    // The board's identity, where its stream sends one: the id the wizard saves it under.
    if (!s.device_identity.empty())
        source += "; board " + QString::fromStdString(s.device_identity);
    // Why the wizard takes a fit to this stream for a residual (an autopilot's HEARTBEAT).
    if (!s.readings_corrected_by.empty())
        source += "; readings corrected by " + QString::fromStdString(s.readings_corrected_by);
    source_->setText(source);
    // The dock does not follow a wrapped label's height for its width: without a minimum the
    // row kept the one line of "-" and cut the second (measured at 1300 x 850).
    if (const int needed = source_->heightForWidth(source_->width());
        needed > 0 && needed != source_->minimumHeight())
        source_->setMinimumHeight(needed);
    if (wizard_ && wizard_->boardId().isEmpty() && !s.device_identity.empty())
        wizard_->setBoardId(QString::fromStdString(s.device_identity));
    if (session_.recording())
        recording_->setText(QString("recording %1 s: %2")
                                .arg(record_clock_.elapsed() / 1000.0, 0, 'f', 1)
                                .arg(record_name_.section('/', -1)));
}

void MainWindow::closeEvent(QCloseEvent* e) {
    QSettings settings;
    settings.setValue("window/geometry", saveGeometry());
    settings.setValue("window/state", saveState());
    // The demo's pseudo-terminal goes with the demo: the port a user chose stays remembered.
    if (!demo_board_ || port_->currentText() != demo_board_->pty()) {
        settings.setValue("link/port", port_->currentText());
        settings.setValue("link/baud", baud_->currentText());
        settings.setValue("link/protocol", protocol_->currentText());
    }
    settings.setValue("filter/name", filter_panel_->filterName(0));
    settings.setValue("filter/comparison", filter_panel_->filterName(1));
    session_.stopRecording();
    session_.close();
    replay_.pause();
    if (wizard_) wizard_->close();
    QMainWindow::closeEvent(e);
}

}  // namespace imuwb::views
