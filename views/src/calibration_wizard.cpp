// SPDX-License-Identifier: GPL-3.0-or-later
#include "imuwb/views/calibration_wizard.h"

#include <QApplication>
#include <QDoubleSpinBox>
#include <QFileDialog>
#include <QFileInfo>
#include <QFormLayout>
#include <QHBoxLayout>
#include <QHeaderView>
#include <QInputDialog>
#include <QLabel>
#include <QListWidget>
#include <QMessageBox>
#include <QProgressBar>
#include <QPushButton>
#include <QSettings>
#include <QStackedWidget>
#include <QSysInfo>
#include <QTableWidget>
#include <QTime>
#include <QVBoxLayout>
#include <QtConcurrent/QtConcurrentRun>
#include <numbers>

#include "imuwb/device/demo_board.h"
#include "imuwb/device/live_session.h"
#include "imuwb/device/replay_session.h"
#include "imuwb/flightlog/flight_log_session.h"
#include "imuwb/io/atomic_file.h"
#include "imuwb/io/calibration_exports.h"
#include "imuwb/io/calibration_json.h"
#include "imuwb/registry/board_registry.h"
#include "imuwb/views/allan_plot.h"
#include "imuwb/views/magnetometer_cloud_view.h"
#include "imuwb/views/pose_guide.h"
#include "imuwb/views/thermal_plot.h"
#include "imuwb/wizard/counted.h"

namespace imuwb::views {

namespace {
constexpr double kDeg = 180.0 / std::numbers::pi;

QLabel* wrappingLabel(QWidget* parent) {
    auto* l = new QLabel(parent);
    l->setWordWrap(true);
    l->setTextInteractionFlags(Qt::TextSelectableByMouse);
    return l;
}

QString bullets(const std::vector<std::string>& lines) {
    QString out;
    for (const std::string& l : lines) out += "\u2022 " + QString::fromStdString(l) + "\n";
    return out.trimmed();
}

QString passFail(bool pass) {
    return pass ? "<span style='color:#5c5'>pass</span>" : "<span style='color:#e66'>fail</span>";
}

QString number(double v, int precision = 4) { return QString::number(v, 'g', precision); }
}  // namespace

CalibrationWizard::CalibrationWizard(device::LiveSession& session, device::ReplaySession* replay,
                                     QWidget* parent)
    : QDialog(parent), session_(session) {
    setWindowTitle("Calibration wizard");
    setObjectName("CalibrationWizard");
    resize(1100, 760);
    auto* layout = new QHBoxLayout(this);
    steps_ = new QListWidget(this);
    steps_->addItems({"1  Magnetometer", "2  Accelerometer", "3  Gyro", "4  Temperature (optional)",
                      "5  Results"});
    steps_->setFixedWidth(210);
    steps_->setToolTip("the steps; each collects the live stream while it is shown");
    pages_ = new QStackedWidget(this);
    pages_->addWidget(buildMagnetometerPage());
    pages_->addWidget(buildAccelerometerPage());
    pages_->addWidget(buildGyroscopePage());
    pages_->addWidget(buildTemperaturePage());
    pages_->addWidget(buildResultsPage());
    auto* right = new QVBoxLayout;
    demo_bar_ = new QWidget(this);
    demo_bar_->setObjectName("demoTimeline");
    auto* demo_layout = new QHBoxLayout(demo_bar_);
    demo_layout->setContentsMargins(0, 0, 0, 0);
    demo_text_ = wrappingLabel(demo_bar_);
    demo_skip_ = new QPushButton("Skip to next part", demo_bar_);
    demo_skip_->setToolTip("the simulated board jumps to the start of its next part");
    demo_layout->addWidget(demo_text_, 1);
    demo_layout->addWidget(demo_skip_);
    demo_bar_->hide();
    right->addWidget(demo_bar_);
    right->addWidget(pages_, 1);
    auto* buttons = new QHBoxLayout;
    back_ = new QPushButton("< Back", this);
    next_ = new QPushButton("Next >", this);
    auto* close = new QPushButton("Close", this);
    buttons->addStretch();
    buttons->addWidget(back_);
    buttons->addWidget(next_);
    buttons->addWidget(close);
    right->addLayout(buttons);
    layout->addWidget(steps_);
    layout->addLayout(right, 1);

    connect(steps_, &QListWidget::currentRowChanged, this,
            [this](int row) { setStep(static_cast<Step>(row)); });
    connect(back_, &QPushButton::clicked, this,
            [this] { setStep(static_cast<Step>(std::max(0, pages_->currentIndex() - 1))); });
    connect(next_, &QPushButton::clicked, this, [this] {
        setStep(
            static_cast<Step>(std::min(static_cast<int>(kResults), pages_->currentIndex() + 1)));
    });
    connect(close, &QPushButton::clicked, this, &QDialog::close);
    connect(&session_, &device::LiveSession::batch, this, &CalibrationWizard::onBatch);
    if (replay)
        connect(replay, &device::ReplaySession::played, this,
                [this, replay](const device::LiveBatch& b) { collect(b, &replay->session()); });
    connect(&session_, &device::LiveSession::connectionChanged, this,
            &CalibrationWizard::updateControls);
    connect(&session_, &device::LiveSession::calibrationEcho, this,
            [this](bool verified, const QString& message) {
                action_status_->setText((verified ? "\u2713 " : "\u2717 ") + message);
            });
    connect(&gyro_fit_, &QFutureWatcher<void>::finished, this,
            &CalibrationWizard::onStepFitFinished);
    connect(&thermal_fit_, &QFutureWatcher<void>::finished, this,
            &CalibrationWizard::onStepFitFinished);
    connect(&results_fit_, &QFutureWatcher<ResultsOutcome>::finished, this, [this] {
        ResultsOutcome outcome = results_fit_.result();
        updateControls();
        takeResult(std::move(outcome.result), outcome.error);
    });
    refresh_.setInterval(200);
    connect(&refresh_, &QTimer::timeout, this, [this] {
        if (dirty_) refresh();
        refreshDemoTimeline();
    });
    refresh_.start();
    updateControls();
    setStep(kMagnetometer);
}

CalibrationWizard::~CalibrationWizard() {
    gyro_fit_.waitForFinished();
    thermal_fit_.waitForFinished();
    results_fit_.waitForFinished();
}

CalibrationWizard::Step CalibrationWizard::step() const {
    return static_cast<Step>(pages_->currentIndex());
}

void CalibrationWizard::setStep(Step s) {
    pages_->setCurrentIndex(s);
    if (steps_->currentRow() != s) steps_->setCurrentRow(s);
    back_->setEnabled(s > kMagnetometer);
    next_->setEnabled(s < kResults);
    if (s == kResults) startResults();
    dirty_ = true;
}

QWidget* CalibrationWizard::buildMagnetometerPage() {
    auto* page = new QWidget(this);
    auto* layout = new QHBoxLayout(page);
    cloud_ = new MagnetometerCloudView(page);
    cloud_->setToolTip(
        "the field corrected by the current fit, divided by its strength: on the sphere when "
        "the fit is good; cells turn green as samples fill them. Drag to orbit, wheel to zoom");
    auto* side = new QVBoxLayout;
    auto* intro = wrappingLabel(page);
    intro->setText(
        "<b>Magnetometer</b><br>Turn the board slowly through every orientation, away from "
        "steel and cables, until the coverage bar is full and the fit passes.");
    mag_progress_ = new QProgressBar(page);
    mag_progress_->setFormat("coverage %p % of the goal");
    mag_progress_->setToolTip("cells of the sphere with samples, toward the goal");
    mag_quality_ = wrappingLabel(page);
    mag_quality_->setTextFormat(Qt::RichText);
    mag_hints_ = wrappingLabel(page);
    auto* restart = mag_restart_ = new QPushButton("Restart this step", page);
    connect(restart, &QPushButton::clicked, this, [this] {
        magnetometer_.clear();
        fed_by_.magnetometer.clear();
        dirty_ = true;
    });
    side->addWidget(intro);
    side->addWidget(mag_progress_);
    side->addWidget(mag_quality_);
    side->addWidget(mag_hints_, 1);
    side->addWidget(restart);
    layout->addWidget(cloud_, 3);
    layout->addLayout(side, 2);
    return page;
}

QWidget* CalibrationWizard::buildAccelerometerPage() {
    auto* page = new QWidget(this);
    auto* layout = new QVBoxLayout(page);
    auto* intro = wrappingLabel(page);
    intro->setText(
        "<b>Accelerometer</b><br>Lay the board on each of its six faces and in tilted poses "
        "between them. Hold each one still until the countdown ends; a pose counts once.");
    poses_ = new PoseGuide(page);
    countdown_ = new QLabel(page);
    QFont big = countdown_->font();
    big.setPointSize(big.pointSize() * 2);
    countdown_->setFont(big);
    acc_progress_ = new QProgressBar(page);
    acc_progress_->setFormat("poses %p %");
    acc_fit_ = wrappingLabel(page);
    acc_residuals_ = new QTableWidget(0, 3, page);
    acc_residuals_->setHorizontalHeaderLabels({"pose", "down axis", "|a| - g after the fit [mg]"});
    acc_residuals_->horizontalHeader()->setStretchLastSection(true);
    acc_residuals_->setEditTriggers(QAbstractItemView::NoEditTriggers);
    acc_hints_ = wrappingLabel(page);
    auto* restart = acc_restart_ = new QPushButton("Restart this step", page);
    connect(restart, &QPushButton::clicked, this, [this] {
        accelerometer_.clear();
        fed_by_.accelerometer.clear();
        dirty_ = true;
    });
    auto* row = new QHBoxLayout;
    auto* left = new QVBoxLayout;
    left->addWidget(countdown_);
    left->addWidget(acc_progress_);
    left->addWidget(acc_fit_);
    left->addWidget(acc_hints_, 1);
    left->addWidget(restart);
    row->addLayout(left, 1);
    row->addWidget(acc_residuals_, 1);
    layout->addWidget(intro);
    layout->addWidget(poses_);
    layout->addLayout(row, 1);
    return page;
}

QWidget* CalibrationWizard::buildGyroscopePage() {
    auto* page = new QWidget(this);
    auto* layout = new QVBoxLayout(page);
    auto* intro = wrappingLabel(page);
    intro->setText(
        "<b>Gyro</b><br>Lay the board down where nothing shakes it and record it still. A "
        "minute gives the bias and the white noise; ten minutes or more put the noise model "
        "(white noise, bias sigma and beta) into the profile; beta, the bias's inverse "
        "correlation time, is pinned down (its 95 % interval closed at both ends) only by an "
        "hour or more. The recording starts again if the board moves.");
    auto* controls = new QHBoxLayout;
    gyro_seconds_ = new QDoubleSpinBox(page);
    gyro_seconds_->setRange(10.0, wizard::GyroscopeStep::kMaxDuration_s);
    gyro_seconds_->setValue(60.0);
    gyro_seconds_->setSuffix(" s");
    gyro_seconds_->setToolTip(
        "length of the still recording [s], up to 4 h (every sample is kept: 80 bytes each)");
    gyro_start_ = new QPushButton("Start still recording", page);
    connect(gyro_start_, &QPushButton::clicked, this,
            [this] { startGyroRecording(gyro_seconds_->value()); });
    controls->addWidget(new QLabel("Duration", page));
    controls->addWidget(gyro_seconds_);
    controls->addWidget(gyro_start_);
    controls->addStretch();
    gyro_progress_ = new QProgressBar(page);
    gyro_progress_->setFormat("%p %");
    gyro_status_ = wrappingLabel(page);
    gyro_hints_ = wrappingLabel(page);
    allan_ = new AllanPlot(page);
    layout->addWidget(intro);
    layout->addLayout(controls);
    layout->addWidget(gyro_progress_);
    layout->addWidget(allan_, 1);
    layout->addWidget(gyro_status_);
    layout->addWidget(gyro_hints_);
    return page;
}

QWidget* CalibrationWizard::buildTemperaturePage() {
    auto* page = new QWidget(this);
    auto* layout = new QVBoxLayout(page);
    auto* intro = wrappingLabel(page);
    intro->setText(
        "<b>Temperature (optional)</b><br>A MEMS gyro's bias moves with its temperature more "
        "than with anything else. Chill the board (a fridge, in a bag against condensation), "
        "power it, lay it still in one orientation and press Start: while it warms the dots "
        "show each axis's bias per 0.5 K. Stop once it has warmed 10 K or more (30 K for a "
        "good curve) and settled; the fitted curves go into the profile and the PX4 / "
        "ArduPilot / C exports. Skip this step if the board sends no temperature.");
    auto* controls = new QHBoxLayout;
    temp_record_ = new QPushButton("Start recording", page);
    connect(temp_record_, &QPushButton::clicked, this, [this] {
        if (temperature_->recording())
            stopTemperatureRecording();
        else
            startTemperatureRecording();
    });
    controls->addWidget(temp_record_);
    controls->addStretch();
    temp_progress_ = new QProgressBar(page);
    temp_progress_->setFormat("%p % of the 10 K the fit needs");
    temp_status_ = wrappingLabel(page);
    temp_hints_ = wrappingLabel(page);
    thermal_plot_ = new ThermalPlot(page);
    layout->addWidget(intro);
    layout->addLayout(controls);
    layout->addWidget(temp_progress_);
    layout->addWidget(thermal_plot_, 1);
    layout->addWidget(temp_status_);
    layout->addWidget(temp_hints_);
    return page;
}

QWidget* CalibrationWizard::buildResultsPage() {
    auto* page = new QWidget(this);
    auto* layout = new QVBoxLayout(page);
    auto* intro = wrappingLabel(page);
    intro->setText(
        "<b>Results</b><br>Every fitted parameter with its standard deviation (1 sigma). "
        "Save the profile, export it, send it to the board, or apply it to the live stream.");
    parameters_ = new QTableWidget(0, 4, page);
    parameters_->setHorizontalHeaderLabels({"parameter", "value", "sigma", "unit"});
    parameters_->horizontalHeader()->setSectionResizeMode(0, QHeaderView::Stretch);
    parameters_->setEditTriggers(QAbstractItemView::NoEditTriggers);
    notes_ = wrappingLabel(page);
    action_status_ = wrappingLabel(page);
    action_status_->setObjectName("actionStatus");
    auto* buttons = new QHBoxLayout;
    auto* recompute = fit_again_ = new QPushButton("Fit again", page);
    auto* save = save_ = new QPushButton("Save profile...", page);
    auto* to_registry = save_registry_ = new QPushButton("Save to registry", page);
    auto* header = export_header_ = new QPushButton("Export C header...", page);
    auto* ardupilot = export_ardupilot_ = new QPushButton("Export ArduPilot...", page);
    auto* send = send_ = new QPushButton("Send to board", page);
    send->setToolTip(
        "MotionCal's calibration packet; a MotionCal board echoes it back, which is "
        "checked");
    auto* apply = apply_ = new QPushButton("Apply to live stream", page);
    apply->setToolTip("the profile corrects the live samples before the filters from now on");
    for (QPushButton* b : {save, to_registry, header, ardupilot, send, apply}) b->setEnabled(false);
    connect(to_registry, &QPushButton::clicked, this, [this] {
        QString id = board_id_;
        if (id.isEmpty()) {
            bool ok = false;
            id = QInputDialog::getText(
                this, "Save to registry",
                "Board id (its serial number; 1 to 64 of A-Z a-z 0-9 . _ - :)", QLineEdit::Normal,
                {}, &ok);
            if (!ok) return;
        }
        saveToRegistry(id);
    });
    connect(recompute, &QPushButton::clicked, this, &CalibrationWizard::startResults);
    connect(save, &QPushButton::clicked, this, [this] {
        const QString path = QFileDialog::getSaveFileName(this, "Save calibration profile",
                                                          "calibration.json", "Profile (*.json)");
        if (!path.isEmpty()) saveProfile(path);
    });
    connect(header, &QPushButton::clicked, this, [this] { exportAs("header"); });
    connect(ardupilot, &QPushButton::clicked, this, [this] { exportAs("ardupilot"); });
    connect(send, &QPushButton::clicked, this, &CalibrationWizard::sendToBoard);
    connect(apply, &QPushButton::clicked, this, &CalibrationWizard::applyToLiveStream);
    for (QPushButton* b : {recompute, save, to_registry, header, ardupilot, send, apply})
        buttons->addWidget(b);
    layout->addWidget(intro);
    layout->addWidget(parameters_, 1);
    layout->addWidget(notes_);
    layout->addLayout(buttons);
    layout->addWidget(action_status_);
    return page;
}

void CalibrationWizard::onBatch(const device::LiveBatch& b) { collect(b, nullptr); }

void CalibrationWizard::collect(const device::LiveBatch& b, const Session* replayed) {
    if (results_fit_.isRunning()) return;  // the worker reads the steps
    // What corrected the readings: a replayed session's metadata says, and a live stream says it
    // itself (an autopilot's HEARTBEAT, Decoder::readingsCorrectedBy), as the same metadata.
    const Session* source = replayed;
    Session live;
    if (!source) {
        live.metadata = flightlog::streamCorrections(session_.readingsCorrectedBy());
        if (!live.metadata.empty()) source = &live;
    }
    // The corrections go with a step only when the step took its samples: a step drops the
    // samples it has seen (a replay played again) and those it does not record.
    const auto into = [&](auto& step, wizard::CorrectedReadings& fed_by) {
        const std::vector<ImuSample>& kept = step.samples();
        const std::size_t before = kept.size();
        const double last_before = kept.empty() ? 0.0 : kept.back().t_s;
        step.add(b.raw);
        const bool took =
            kept.size() != before || (!kept.empty() && kept.back().t_s != last_before);
        if (source && took) fed_by.note(*source);
    };
    switch (step()) {
        case kMagnetometer:
            into(magnetometer_, fed_by_.magnetometer);
            break;
        case kAccelerometer:
            into(accelerometer_, fed_by_.accelerometer);
            break;
        case kGyroscope: {
            if (gyro_fit_.isRunning()) break;
            // The step starts again by itself when the board moves: what it had is gone.
            const int restarts = gyroscope_->restarts();
            into(*gyroscope_, fed_by_.gyroscope);
            if (gyroscope_->restarts() != restarts) {
                fed_by_.gyroscope.clear();
                if (source && !gyroscope_->samples().empty()) fed_by_.gyroscope.note(*source);
            }
            if (gyroscope_->readyToFit()) {
                gyro_status_->setText("fitting the noise model ...");
                gyro_fit_.setFuture(QtConcurrent::run([step = gyroscope_] { step->finish(); }));
                updateControls();
            }
            break;
        }
        case kTemperature:
            if (thermal_fit_.isRunning()) break;
            into(*temperature_, fed_by_.temperature);
            break;
        case kResults:
            return;
    }
    dirty_ = true;
}

void CalibrationWizard::refresh() {
    dirty_ = false;
    switch (step()) {
        case kMagnetometer:
            refreshMagnetometer();
            break;
        case kAccelerometer:
            refreshAccelerometer();
            break;
        case kGyroscope:
            // While the worker fits, the step is its: nothing here reads it.
            if (!gyro_fit_.isRunning()) refreshGyroscope();
            break;
        case kTemperature:
            if (!thermal_fit_.isRunning()) refreshTemperature();
            break;
        case kResults:
            break;
    }
    for (int i = 0; i < 4; ++i) {
        const bool done = i == 0   ? magnetometer_.done()
                          : i == 1 ? accelerometer_.done()
                          : i == 2 ? !gyro_fit_.isRunning() && gyroscope_->done()
                                   : !thermal_fit_.isRunning() && temperature_->done();
        steps_->item(i)->setIcon(QApplication::style()->standardIcon(
            done ? QStyle::SP_DialogApplyButton : QStyle::SP_MediaPlay));
    }
}

void CalibrationWizard::refreshMagnetometer() {
    cloud_->setCloud(magnetometer_.correctedPoints(), magnetometer_.coverage());
    mag_progress_->setValue(static_cast<int>(100.0 * magnetometer_.progress()));
    QString q = QString("%1 samples kept, %2 % of the sphere covered")
                    .arg(magnetometer_.samples().size())
                    .arg(magnetometer_.coverage().cellsHit());
    if (const auto& fit = magnetometer_.fit()) {
        const calib::MagnetometerQuality& m = fit->quality;
        const Vec3& b = fit->calibration.hard_iron_uT;
        q += QString("<br>field %1 µT, hard iron (%2, %3, %4) µT")
                 .arg(fit->calibration.field_norm_uT, 0, 'f', 2)
                 .arg(b.x(), 0, 'f', 2)
                 .arg(b.y(), 0, 'f', 2)
                 .arg(b.z(), 0, 'f', 2);
        if (const auto sigma = magnetometer_.hardIronSigmaPercent())
            q += QString("<br>hard iron known to ±%1 % of the field (goal %2 %) %3")
                     .arg(*sigma, 0, 'f', 3)
                     .arg(magnetometer_.options().hard_iron_sigma_goal_pct, 0, 'f', 2)
                     .arg(passFail(magnetometer_.precise()));
        q += QString("<br>residual %1 % of the field (held out %2 %) %3")
                 .arg(m.residual_rms_pct, 0, 'f', 2)
                 .arg(m.holdout_rms_pct, 0, 'f', 2)
                 .arg(passFail(m.residual_rms_pct < 1.0));
        q += QString(
                 "<br>MotionCal figures: gaps %1 (&lt; 15) %2, variance %3 % (&lt; 4.5) %4, "
                 "wobble %5 % (&lt; 4) %6, fit error %7 % (&lt; 5) %8")
                 .arg(m.motioncal_gaps, 0, 'f', 1)
                 .arg(passFail(m.motioncal_gaps < 15.0))
                 .arg(m.motioncal_variance_pct, 0, 'f', 2)
                 .arg(passFail(m.motioncal_variance_pct < 4.5))
                 .arg(m.motioncal_wobble_pct, 0, 'f', 2)
                 .arg(passFail(m.motioncal_wobble_pct < 4.0))
                 .arg(m.motioncal_fit_error_pct, 0, 'f', 2)
                 .arg(passFail(m.motioncal_fit_error_pct < 5.0));
        q += QString("<br>verdict: <b>%1</b>")
                 .arg(QString::fromStdString(m.verdict).toHtmlEscaped());
    }
    mag_quality_->setText(q);
    mag_hints_->setText(bullets(magnetometer_.hints()));
}

void CalibrationWizard::refreshAccelerometer() {
    const auto faces = accelerometer_.facesDone();
    poses_->setPoses(faces, accelerometer_.tiltedPoses(), 6);
    acc_progress_->setValue(static_cast<int>(100.0 * accelerometer_.progress()));
    const auto c = accelerometer_.countdownSeconds();
    countdown_->setText(c ? QString("hold still: %1 s").arg(*c, 0, 'f', 1)
                        : accelerometer_.stillForSeconds() > 0.0 ? QString("pose taken")
                                                                 : QString("moving"));
    const auto& poses = accelerometer_.poses();
    acc_residuals_->setRowCount(static_cast<int>(poses.size()));
    for (std::size_t i = 0; i < poses.size(); ++i) {
        const int r = static_cast<int>(i);
        acc_residuals_->setItem(r, 0, new QTableWidgetItem(QString::number(i + 1)));
        acc_residuals_->setItem(
            r, 1,
            new QTableWidgetItem(poses[i].face >= 0
                                     ? wizard::kFaceNames[static_cast<std::size_t>(poses[i].face)]
                                     : "tilted"));
        acc_residuals_->setItem(
            r, 2,
            new QTableWidgetItem(accelerometer_.fit()
                                     ? QString::number(poses[i].residual_mg, 'f', 2)
                                     : QString("-")));
    }
    if (const auto& fit = accelerometer_.fit()) {
        const auto& a = fit->calibration;
        acc_fit_->setText(
            QString("fit (%1 parameters, by AICc): residual %2 mg RMS over %3\n"
                    "bias (%4, %5, %6) m/s², scale (%7, %8, %9)")
                .arg(fit->quality.parameters)
                .arg(fit->quality.residual_rms_mg, 0, 'f', 2)
                .arg(QString::fromStdString(wizard::counted(fit->quality.poses, "pose")))
                .arg(a.bias_mps2.x(), 0, 'f', 4)
                .arg(a.bias_mps2.y(), 0, 'f', 4)
                .arg(a.bias_mps2.z(), 0, 'f', 4)
                .arg(a.scale.x(), 0, 'f', 5)
                .arg(a.scale.y(), 0, 'f', 5)
                .arg(a.scale.z(), 0, 'f', 5));
    } else {
        acc_fit_->setText(QString("%1: the fit needs six distinct ones")
                              .arg(QString::fromStdString(
                                  wizard::counted(accelerometer_.poses().size(), "pose"))));
    }
    acc_hints_->setText(bullets(accelerometer_.hints()));
}

void CalibrationWizard::startGyroRecording(double seconds) {
    gyroscope_ = std::make_shared<wizard::GyroscopeStep>();
    fed_by_.gyroscope.clear();
    gyroscope_->start(seconds);
    allan_->clear();
    gyro_plotted_ = false;
    gyro_start_->setText("Restart still recording");
    dirty_ = true;
}

void CalibrationWizard::refreshGyroscope() {
    gyro_progress_->setValue(static_cast<int>(100.0 * gyroscope_->progress()));
    QString status = gyroscope_->recording() ? QString("recording: %1 of %2 s still")
                                                   .arg(gyroscope_->recordedSeconds(), 0, 'f', 1)
                                                   .arg(gyroscope_->durationSeconds(), 0, 'f', 0)
                                             : QString("not recording");
    if (gyroscope_->restarts() > 0)
        status += QString(" (restarted %1 times)").arg(gyroscope_->restarts());
    if (const auto& fit = gyroscope_->fit()) {
        const Vec3 b = fit->calibration.bias_radps * kDeg;
        status = QString("recorded %1 s: bias (%2, %3, %4) °/s")
                     .arg(fit->still_seconds, 0, 'f', 1)
                     .arg(b.x(), 0, 'f', 4)
                     .arg(b.y(), 0, 'f', 4)
                     .arg(b.z(), 0, 'f', 4);
        if (fit->noise) {
            const auto& n = *fit->noise;
            status += QString("\nwhite noise (%1, %2, %3) °/s/√Hz")
                          .arg(number(n[0].white_noise_radps_sqrthz * kDeg, 3))
                          .arg(number(n[1].white_noise_radps_sqrthz * kDeg, 3))
                          .arg(number(n[2].white_noise_radps_sqrthz * kDeg, 3));
            if (gyroscope_->noiseModelForProfile() && fit->gauss_markov) {
                const auto& l = *fit->gauss_markov;
                status += "\nbias beta, 95 % interval:";
                for (int a = 0; a < 3; ++a)
                    status += QString(" %1 %2 (%3%4 .. %5%6)")
                                  .arg(QChar("xyz"[a]))
                                  .arg(number(l[a].beta_per_s, 3))
                                  .arg(l[a].beta_low_closed ? "" : "<")
                                  .arg(number(l[a].beta_low_per_s, 2))
                                  .arg(number(l[a].beta_high_per_s, 2))
                                  .arg(l[a].beta_high_closed ? "" : "+");
                status += " 1/s";
                if (!(l[0].resolved() && l[1].resolved() && l[2].resolved()))
                    status += " (an open end is not resolved by this record)";
            } else if (gyroscope_->noiseModelForProfile()) {
                status += QString("; beta (%1, %2, %3) 1/s%4")
                              .arg(number(n[0].gm_beta_per_s, 3))
                              .arg(number(n[1].gm_beta_per_s, 3))
                              .arg(number(n[2].gm_beta_per_s, 3))
                              .arg(n[0].gm_resolved && n[1].gm_resolved && n[2].gm_resolved
                                       ? ""
                                       : " (not resolved by this record)");
            }
        }
        if (!gyro_plotted_) {
            allan_->setData(gyroscope_->allan(), fit->noise);
            gyro_plotted_ = true;
        }
    }
    gyro_status_->setText(status);
    gyro_hints_->setText(bullets(gyroscope_->hints()));
}

void CalibrationWizard::startTemperatureRecording() {
    temperature_ = std::make_shared<wizard::TemperatureStep>();
    fed_by_.temperature.clear();
    temperature_->start();
    thermal_plot_->clear();
    temp_record_->setText("Stop and fit");
    dirty_ = true;
}

void CalibrationWizard::stopTemperatureRecording() {
    temperature_->stop();
    temp_record_->setText("Record again");
    if (temperature_->readyToFit()) {
        temp_status_->setText("fitting the bias against temperature ...");
        thermal_fit_.setFuture(QtConcurrent::run([step = temperature_] { step->finish(); }));
    }
    updateControls();
    dirty_ = true;
}

void CalibrationWizard::refreshTemperature() {
    const wizard::TemperatureStep& t = *temperature_;
    temp_progress_->setValue(static_cast<int>(100.0 * t.progress()));
    QString status;
    if (t.samples().empty()) {
        status = t.recording() ? QString("recording: waiting for samples with a temperature")
                               : QString("not recording");
    } else {
        status = QString("%1: %2 min, %3 to %4 °C (%5 K), %6 bins")
                     .arg(t.recording() ? "recording" : "recorded")
                     .arg(t.recordedSeconds() / 60.0, 0, 'f', 1)
                     .arg(t.minTemperatureC(), 0, 'f', 1)
                     .arg(t.maxTemperatureC(), 0, 'f', 1)
                     .arg(t.spanK(), 0, 'f', 1)
                     .arg(t.bins().size());
    }
    if (t.samplesWithoutTemperature() > 0)
        status += QString("; %1 samples without a temperature").arg(t.samplesWithoutTemperature());
    std::optional<calib::ThermalCalibration> curves;
    if (const auto& fit = t.fit()) {
        curves = fit->calibration;
        const auto& q = fit->quality;
        status += QString("\nfit: %1 still samples; residual RMS gyro (%2, %3, %4) °/s")
                      .arg(q.still_samples)
                      .arg(number(q.gyro[0].residual_rms / kRadPerDeg, 2))
                      .arg(number(q.gyro[1].residual_rms / kRadPerDeg, 2))
                      .arg(number(q.gyro[2].residual_rms / kRadPerDeg, 2));
    }
    thermal_plot_->setData(t.bins(), curves);
    temp_status_->setText(status);
    temp_hints_->setText(bullets(t.hints()));
    temp_record_->setText(t.recording()         ? "Stop and fit"
                          : t.samples().empty() ? "Start recording"
                                                : "Record again");
}

void CalibrationWizard::onStepFitFinished() {
    dirty_ = true;
    updateControls();
    if (results_after_step_fit_ && !gyro_fit_.isRunning() && !thermal_fit_.isRunning()) {
        results_after_step_fit_ = false;
        startResults();
    }
}

namespace {
// The wizard's fit, with the reason when there is nothing to fit.
std::optional<wizard::WizardResult> fitSteps(const wizard::MagnetometerStep& m,
                                             const wizard::AccelerometerStep& a,
                                             const wizard::GyroscopeStep& g,
                                             const wizard::TemperatureStep& t,
                                             const wizard::StepReadings& fed_by, QString& error) {
    try {
        return wizard::finishCalibration(m, a, g, {}, "calibrated with the imu-workbench wizard", t,
                                         fed_by);
    } catch (const std::exception& e) {
        error = e.what();
        return std::nullopt;
    }
}
}  // namespace

bool CalibrationWizard::computeResults() {
    results_fit_.waitForFinished();  // the synchronous form waits, by its contract
    gyro_fit_.waitForFinished();
    thermal_fit_.waitForFinished();
    results_after_step_fit_ = false;
    QApplication::setOverrideCursor(Qt::WaitCursor);
    QString error;
    auto result =
        fitSteps(magnetometer_, accelerometer_, *gyroscope_, *temperature_, fed_by_, error);
    if (result) result->profile.board_rotation = session_.boardRotation();
    QApplication::restoreOverrideCursor();
    takeResult(std::move(result), error);
    return result_.has_value();
}

void CalibrationWizard::startResults() {
    if (results_fit_.isRunning()) return;
    if (gyro_fit_.isRunning() || thermal_fit_.isRunning()) {
        results_after_step_fit_ = true;
        notes_->setText(QString("waiting for the %1 fit to finish ...")
                            .arg(gyro_fit_.isRunning() ? "gyro" : "temperature"));
        return;
    }
    notes_->setText("fitting ...");
    action_status_->setText("fitting the collected steps ...");
    // A snapshot of the steps: what the fit reads cannot change under it.
    results_fit_.setFuture(QtConcurrent::run(
        [magnetometer = magnetometer_, accelerometer = accelerometer_, gyroscope = gyroscope_,
         temperature = temperature_, fed_by = fed_by_, rotation = session_.boardRotation()] {
            ResultsOutcome outcome;
            outcome.result = fitSteps(magnetometer, accelerometer, *gyroscope, *temperature, fed_by,
                                      outcome.error);
            // The steps' samples were turned by the live session's board rotation.
            if (outcome.result) outcome.result->profile.board_rotation = rotation;
            return outcome;
        }));
    updateControls();
}

void CalibrationWizard::setDemoBoard(device::DemoBoard* board) {
    if (demo_) disconnect(demo_skip_, nullptr, demo_, nullptr);
    demo_ = board;
    demo_bar_->setVisible(board != nullptr);
    if (board) {
        connect(demo_skip_, &QPushButton::clicked, board, &device::DemoBoard::skipToNextPart);
        connect(board, &device::DemoBoard::timelineChanged, this,
                &CalibrationWizard::refreshDemoTimeline);
    }
    refreshDemoTimeline();
}

namespace {
// The demo scenario's part each step collects (simulation/trajectory.h, workbench-demo).
const char* partForStep(CalibrationWizard::Step step) {
    switch (step) {
        case CalibrationWizard::kMagnetometer:
            return "tumble";
        case CalibrationWizard::kAccelerometer:
            return "six-pose";
        case CalibrationWizard::kGyroscope:
            return "static";
        case CalibrationWizard::kTemperature:
            return "thermal-soak";
        case CalibrationWizard::kResults:
            break;
    }
    return nullptr;
}

QString wallSeconds(double board_s, double speed) {
    const int s = static_cast<int>(std::ceil(board_s / speed));
    return s < 120 ? QString("%1 s").arg(s) : QString("%1 min %2 s").arg(s / 60).arg(s % 60);
}
}  // namespace

QString CalibrationWizard::demoTimelineText() const {
    if (!demo_) return {};
    const auto now = demo_->positionNow();
    const device::DemoTimeline& t = demo_->timeline();
    if (!now) return "Simulated board: waiting for its timeline ...";
    const auto name = [&](int i) {
        return QString::fromStdString(t.parts[static_cast<std::size_t>(i)].scenario);
    };
    QString text = now->part >= 0
                       ? QString("Simulated board: now <b>%1</b> (part %2 of %3, %4 left)")
                             .arg(name(now->part))
                             .arg(now->part + 1)
                             .arg(t.parts.size())
                             .arg(wallSeconds(t.parts[static_cast<std::size_t>(now->part)].end_s -
                                                  now->scenario_s,
                                              t.speed))
                       : QString("Simulated board: turning to its next pose");
    text += QString("; next: <b>%1</b> in %2")
                .arg(name(now->next_part), wallSeconds(now->to_next_s, t.speed));
    if (t.speed != 1.0) text += QString(" (at %1x speed)").arg(t.speed);
    if (const char* wanted = partForStep(step())) {
        int where = -1;
        for (std::size_t i = 0; i < t.parts.size(); ++i)
            if (t.parts[i].scenario == wanted) where = static_cast<int>(i);
        if (where < 0) {
            text += QString(
                        ".<br>This step needs <b>%1</b>, which the board's scenario does not "
                        "play.")
                        .arg(wanted);
        } else if (where == now->part) {
            text += ".<br>That is what this step needs.";
        } else {
            const auto& p = t.parts[static_cast<std::size_t>(where)];
            double to = p.begin_s - now->scenario_s;
            if (to < 0.0) to += t.loop_s;
            text += QString(".<br>This step needs <b>%1</b>: it starts in %2.")
                        .arg(wanted, wallSeconds(to, t.speed));
        }
    }
    return text;
}

void CalibrationWizard::refreshDemoTimeline() {
    if (!demo_) return;
    demo_text_->setText(demoTimelineText());
    demo_skip_->setEnabled(demo_->running());
}

void CalibrationWizard::updateControls() {
    const bool results = results_fit_.isRunning(), gyro = gyro_fit_.isRunning(),
               thermal = thermal_fit_.isRunning();
    const QString busy = "disabled while a fit reads the steps";
    for (QPushButton* b : {mag_restart_, acc_restart_}) {
        b->setEnabled(!results);
        b->setToolTip(results ? busy : "clear this step's samples and start it again");
    }
    gyro_start_->setEnabled(!results && !gyro);
    gyro_start_->setToolTip(results || gyro ? busy : "record the board still for the duration");
    temp_record_->setEnabled(!results && !thermal);
    temp_record_->setToolTip(results || thermal ? busy
                                                : "record the still board while its temperature "
                                                  "changes; stop to fit");
    fit_again_->setEnabled(!results && !gyro && !thermal);
    // What acts on the result waits for one: with no fit there is nothing to save or send.
    const bool have = result_.has_value() && !results;
    const QString none = results ? "a fit is running" : "nothing fitted yet: collect a step first";
    for (QPushButton* b : {save_, save_registry_, export_header_, export_ardupilot_, apply_}) {
        b->setEnabled(have);
        if (!have) b->setToolTip(none);
    }
    if (have) {
        save_->setToolTip("write the profile as JSON");
        save_registry_->setToolTip(
            board_id_.isEmpty() ? "save the profile in the board registry under an id you give"
                                : "save the profile in the board registry under " + board_id_);
        export_header_->setToolTip("the profile as a C header for the firmware, in body axes");
        export_ardupilot_->setToolTip("the profile as ArduPilot INS_/COMPASS_ parameters");
        apply_->setToolTip("the profile corrects the live samples before the filters from now on");
    }
    if (have && !result_->fitted_on_corrected_log.empty())
        apply_->setToolTip(
            "a residual: it corrects readings the board's stored calibration has already "
            "corrected (an autopilot's own stream, live or logged), not a board's raw readings; "
            "for a log's replay, save it and load it (File > Load calibration profile)");
    // A residual (of a replayed log, of an autopilot's stream) may be saved (loaded, it corrects
    // such readings), not exported, sent or kept in the registry as the board's calibration.
    if (const QString why = have ? residualRefusal(false) : QString(); !why.isEmpty()) {
        for (QPushButton* b : {export_header_, export_ardupilot_, save_registry_}) {
            b->setEnabled(false);
            b->setToolTip("not the board's calibration: " + why);
        }
    }
    const bool live = session_.isOpen();
    const QString not_sent = have ? residualRefusal(true) : QString();
    send_->setEnabled(have && live && not_sent.isEmpty());
    send_->setToolTip(!have                 ? none
                      : !not_sent.isEmpty() ? "not the board's calibration: " + not_sent
                      : !live               ? "no board connected"
                                            : "MotionCal's calibration packet; a MotionCal board "
                                              "echoes it back, which is checked");
}

void CalibrationWizard::takeResult(std::optional<wizard::WizardResult> result,
                                   const QString& error) {
    result_ = std::move(result);
    if (result_ && !board_id_.isEmpty()) result_->profile.board = board_id_.toStdString();
    ++fits_done_;
    const QString when = QTime::currentTime().toString("HH:mm:ss");
    if (result_) {
        showResults();
        action_status_->setText(
            QString("fitted at %1 (fit %2 of this wizard)").arg(when).arg(fits_done_));
    } else {
        notes_->setText("Nothing to fit yet: " + error);
        parameters_->setRowCount(0);
        action_status_->setText(QString("no fit at %1").arg(when));
    }
    updateControls();
    emit resultsReady(result_.has_value());
}

void CalibrationWizard::showResults() {
    parameters_->setRowCount(0);
    auto row = [&](const QString& name, double value, double sigma, const QString& unit,
                   int precision = 5) {
        const int r = parameters_->rowCount();
        parameters_->insertRow(r);
        parameters_->setItem(r, 0, new QTableWidgetItem(name));
        parameters_->setItem(r, 1, new QTableWidgetItem(QString::number(value, 'g', precision)));
        parameters_->setItem(r, 2, new QTableWidgetItem(QString::number(sigma, 'g', 2)));
        parameters_->setItem(r, 3, new QTableWidgetItem(unit));
    };
    const char* xyz[3] = {"x", "y", "z"};
    const calib::CalibrationProfile& p = result_->profile;
    if (p.magnetometer) {
        const auto& m = *p.magnetometer;
        for (int i = 0; i < 3; ++i)
            row(QString("magnetometer hard iron %1").arg(xyz[i]), m.hard_iron_uT(i),
                m.hard_iron_sigma_uT(i), "µT");
        for (int i = 0; i < 3; ++i)
            for (int j = i; j < 3; ++j)
                row(QString("magnetometer soft iron W%1%2").arg(i + 1).arg(j + 1),
                    m.soft_iron(i, j), m.soft_iron_sigma(i, j), "-");
        row("magnetometer field", m.field_norm_uT, m.field_norm_sigma_uT, "µT");
        for (int i = 0; i < 3; ++i)
            row(QString("magnetometer alignment %1").arg(xyz[i]), m.alignment_rad(i) * kDeg,
                m.alignment_sigma_rad(i) * kDeg, "°");
    }
    if (p.accelerometer) {
        const auto& a = *p.accelerometer;
        for (int i = 0; i < 3; ++i)
            row(QString("accelerometer bias %1").arg(xyz[i]), a.bias_mps2(i), a.bias_sigma_mps2(i),
                "m/s²");
        for (int i = 0; i < 3; ++i)
            row(QString("accelerometer scale %1").arg(xyz[i]), a.scale(i), a.scale_sigma(i), "-",
                7);
        // The 6-parameter model holds it at 0 with no sigma: no measurement, so no "0 ± 0".
        if (a.misalignment_rad.isZero(0.0) && a.misalignment_sigma_rad.isZero(0.0)) {
            const int r = parameters_->rowCount();
            parameters_->insertRow(r);
            parameters_->setItem(r, 0, new QTableWidgetItem("accelerometer misalignment"));
            parameters_->setItem(r, 1, new QTableWidgetItem("not fitted (11 poses needed)"));
        } else {
            for (int i = 0; i < 3; ++i)
                row(QString("accelerometer misalignment %1").arg(i + 1),
                    a.misalignment_rad(i) * kDeg, a.misalignment_sigma_rad(i) * kDeg, "°");
        }
    }
    if (p.gyroscope) {
        const auto& g = *p.gyroscope;
        for (int i = 0; i < 3; ++i)
            row(QString("gyro bias %1").arg(xyz[i]), g.bias_radps(i) * kDeg,
                g.bias_sigma_radps(i) * kDeg, "°/s");
        for (int i = 0; i < 3; ++i)
            row(QString("gyro scale %1").arg(xyz[i]), g.scale(i), g.scale_sigma(i), "-", 7);
        for (int i = 0; i < 6; ++i)
            row(QString("gyro misalignment %1").arg(i + 1), g.misalignment_rad(i) * kDeg,
                g.misalignment_sigma_rad(i) * kDeg, "°");
    }
    if (p.gyroscope_noise) {
        const auto& n = *p.gyroscope_noise;
        for (int i = 0; i < 3; ++i)
            row(QString("gyro white noise %1").arg(xyz[i]), n.white_noise_radps_sqrthz(i) * kDeg,
                n.white_noise_sigma(i) * kDeg, "°/s/√Hz", 4);
        for (int i = 0; i < 3; ++i)
            row(QString("gyro bias beta %1").arg(xyz[i]), n.gm_beta_per_s(i), n.gm_beta_sigma(i),
                n.hasBetaInterval() ? QString("1/s, 95 %: %1 .. %2")
                                          .arg(n.gm_beta_low_per_s(i), 0, 'g', 2)
                                          .arg(n.gm_beta_high_per_s(i), 0, 'g', 2)
                                    : QString("1/s"),
                4);
        for (int i = 0; i < 3; ++i)
            row(QString("gyro bias sigma %1").arg(xyz[i]), n.gm_sigma_radps(i) * kDeg,
                n.gm_sigma_sigma(i) * kDeg, "°/s", 4);
    }
    if (p.thermal) {
        // Per axis the polynomial's coefficients in d = T - T_ref (thermal_fit.h), up to its order.
        const auto& t = *p.thermal;
        row("temperature reference", t.reference_C, 0.0,
            QString("°C (calibrated %1 .. %2)").arg(t.min_C, 0, 'f', 1).arg(t.max_C, 0, 'f', 1));
        auto curves = [&](const char* what, const std::array<calib::ThermalPolynomial, 3>& polys,
                          double unit, const char* unit_name, int first) {
            for (int i = 0; i < 3; ++i) {
                const auto& c = polys[static_cast<std::size_t>(i)];
                for (int k = first; k <= c.order; ++k)
                    row(QString("%1 %2 c%3").arg(what).arg(xyz[i]).arg(k), c.coefficients(k) / unit,
                        c.sigma(k) / unit,
                        k == 0 ? QString(unit_name) : QString("%1/K^%2").arg(unit_name).arg(k), 4);
            }
        };
        if (t.has_gyro) curves("thermal gyro bias", t.gyro_radps, kRadPerDeg, "°/s", 0);
        if (t.has_accel)
            curves("thermal accelerometer shift", t.accel_mps2, kStandardGravity_mps2 / 1000.0,
                   "mg", 1);
    }
    std::vector<std::string> notes = result_->notes;
    if (result_->magnetometer && result_->magnetometer->magnetometer)
        notes.insert(notes.begin(), "magnetometer quality: " +
                                        result_->magnetometer->magnetometer->quality.verdict);
    // First: it changes what the result is.
    for (auto it = result_->fitted_on_corrected_log.rbegin();
         it != result_->fitted_on_corrected_log.rend(); ++it) {
        const std::string by = flightlog::joinedCorrections(it->second);
        notes.insert(notes.begin(),
                     it->first +
                         ": fitted to readings the board's stored calibration had already "
                         "corrected (" +
                         by +
                         "): a residual on top of it, a check of that calibration. Saved, it "
                         "corrects such readings (File > Load calibration profile for a log's "
                         "replay); it is not exported, sent to the board or kept in the "
                         "registry");
    }
    notes_->setText(bullets(notes));
}

QString CalibrationWizard::saveProfile(const QString& path) {
    if (!result_) {
        action_status_->setText("nothing to save: no step has been fitted");
        return action_status_->text();
    }
    try {
        io::writeCalibrationProfile(result_->profile, path.toStdString(),
                                    result_->fitted_on_corrected_log);
    } catch (const std::exception& e) {
        action_status_->setText(QString("not saved: ") + e.what());
        return action_status_->text();
    }
    action_status_->setText("saved " + path);
    return {};
}

void CalibrationWizard::setBoardId(const QString& board_id) {
    board_id_ = board_id;
    setWindowTitle(board_id.isEmpty() ? "Calibration wizard" : "Calibration wizard: " + board_id);
    if (result_ && !board_id.isEmpty()) result_->profile.board = board_id.toStdString();
    updateControls();
}

QString CalibrationWizard::saveToRegistry(const QString& board_id, const QString& location) {
    const QString id = board_id.isEmpty() ? board_id_ : board_id;
    auto refuse = [this](const QString& why) {
        action_status_->setText("not saved in the registry: " + why);
        return action_status_->text();
    };
    if (!result_) return refuse("no step has been fitted");
    // The registry would refuse it too (board_registry.h); said before it is opened.
    if (const QString why = residualRefusal(false); !why.isEmpty())
        return refuse("not the board's calibration: " + why);
    if (const auto why = io::boardIdError(id.toStdString()))
        return refuse(QString::fromStdString(*why));
    const QString where =
        location.isEmpty() ? QSettings().value("registry/location").toString() : location;
    try {
        calib::CalibrationProfile profile = result_->profile;
        profile.board = id.toStdString();
        registry::BoardRegistry registry(
            where.isEmpty() ? registry::RegistryLocation::defaultLocation()
                            : registry::RegistryLocation::parse(where.toStdString()));
        const QString bench = QSysInfo::machineHostName().left(64);
        const registry::ProfileRecord r =
            registry.add(id.toStdString(), io::formatCalibrationJson(profile),
                         bench.isEmpty() ? "bench" : bench.toStdString());
        action_status_->setText(
            QString("saved in the registry as profile #%1 of board %2%3")
                .arg(r.id)
                .arg(id)
                .arg(r.passed ? (*r.passed ? " (passed)" : " (FAILED its quality gates)") : ""));
    } catch (const std::exception& e) {
        return refuse(e.what());
    }
    return {};
}

QString CalibrationWizard::failedGate() const {
    if (!result_ || !result_->magnetometer || !result_->magnetometer->magnetometer) return {};
    const calib::CalibrationRun& run = *result_->magnetometer;
    return QString::fromStdString(
        io::failedGates({{"magnetometer", run.passed, run.magnetometer->quality.verdict}}));
}

bool CalibrationWizard::acceptFailedFit(const QString& what) {
    const QString failed = failedGate();
    if (failed.isEmpty()) return true;
    const auto answer =
        QMessageBox::warning(this, what + " a failed fit?",
                             "This fit failed its quality gate: " + failed + ".\n\n" + what +
                                 " it anyway? Collecting the step again is the better answer.",
                             QMessageBox::Yes | QMessageBox::No, QMessageBox::No);
    if (answer == QMessageBox::Yes) return true;
    action_status_->setText(QString(what == "Send" ? "not sent" : "not exported") +
                            ": the fit failed its quality gate: " + failed);
    return false;
}

QString CalibrationWizard::residualRefusal(bool magnetometer_only) const {
    if (!result_) return {};
    return QString::fromStdString(io::logResidualRefusal(result_->fitted_on_corrected_log,
                                                         result_->profile, magnetometer_only));
}

QString CalibrationWizard::exportTo(const QString& kind, const QString& path) {
    if (!result_) return "nothing to export: no step has been fitted";
    if (const QString why = residualRefusal(false); !why.isEmpty()) {
        action_status_->setText("not exported: " + why);
        return action_status_->text();
    }
    try {
        const bool header = kind == "header";
        const std::string name = QFileInfo(path).completeBaseName().toStdString();
        const std::string note = io::failedGateNote(failedGate().toStdString(), header);
        io::writeFileAtomically(path.toStdString(),
                                note + (header ? io::firmwareHeader(result_->profile, name)
                                               : io::ardupilotParameters(result_->profile, name)));
        action_status_->setText("exported " + path);
    } catch (const std::exception& e) {
        action_status_->setText(QString("not exported: ") + e.what());
        return action_status_->text();
    }
    return {};
}

void CalibrationWizard::exportAs(const QString& kind) {
    if (!result_) return;
    if (const QString why = residualRefusal(false); !why.isEmpty()) {
        action_status_->setText("not exported: " + why);
        return;
    }
    if (!acceptFailedFit("Export")) return;
    const bool header = kind == "header";
    const QString path = QFileDialog::getSaveFileName(
        this, header ? "Export C header" : "Export ArduPilot parameters",
        header ? "imu_calibration.h" : "calibration.param",
        header ? "C header (*.h)" : "Parameters (*.param *.parm)");
    if (!path.isEmpty()) exportTo(kind, path);
}

void CalibrationWizard::sendToBoard() {
    if (!result_) return;
    // MotionCal's packet, as the CLI's send-calibration.
    if (const QString why = residualRefusal(true); !why.isEmpty()) {
        action_status_->setText("not sent: " + why);
        return;
    }
    if (!acceptFailedFit("Send")) return;
    try {
        session_.sendCalibration(result_->profile);
        action_status_->setText("sent; waiting for the board's echo ...");
    } catch (const std::exception& e) {
        action_status_->setText(QString("not sent: ") + e.what());
    }
}

void CalibrationWizard::applyToLiveStream() {
    if (!result_) return;
    session_.filters().setCalibration(result_->profile);
    action_status_->setText("applied: the live stream is corrected by this profile");
    emit profileApplied("wizard profile of " +
                        QString::fromStdString(result_->profile.created_utc));
}

}  // namespace imuwb::views
