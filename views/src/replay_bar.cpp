// SPDX-License-Identifier: GPL-3.0-or-later
#include "imuwb/views/replay_bar.h"

#include <QComboBox>
#include <QFileDialog>
#include <QFileInfo>
#include <QHBoxLayout>
#include <QLabel>
#include <QMessageBox>
#include <QPushButton>
#include <QSettings>
#include <QSlider>
#include <cmath>

#include "imuwb/device/replay_session.h"

namespace imuwb::views {

namespace {
constexpr int kSliderSteps = 10000;
}

ReplayBar::ReplayBar(device::ReplaySession& replay, QWidget* parent)
    : QWidget(parent), replay_(replay) {
    auto* layout = new QHBoxLayout(this);
    open_ = new QPushButton("Open...", this);
    open_->setToolTip(
        "replay a recording (.raw), a session (.csv), a BROAD trial (.mat), a PX4 "
        "log (.ulg), an ArduPilot log (.bin) or a MAVLink telemetry log (.tlog) (Ctrl+O)");
    play_ = new QPushButton("Play", this);
    play_->setEnabled(false);
    play_->setToolTip("play or pause the replay");
    speed_ = new QComboBox(this);
    for (const char* s : {"0.25x", "0.5x", "1x", "2x", "5x", "10x"}) speed_->addItem(s);
    speed_->setCurrentText("1x");
    speed_->setToolTip("replay speed, a factor of real time");
    timeline_ = new QSlider(Qt::Horizontal, this);
    timeline_->setRange(0, kSliderSteps);
    timeline_->setEnabled(false);
    timeline_->setToolTip("the playhead: drag to move it; the filters run up to it");
    time_ = new QLabel("no file", this);
    time_->setMinimumWidth(220);
    layout->addWidget(open_);
    layout->addWidget(play_);
    layout->addWidget(speed_);
    layout->addWidget(timeline_, 1);
    layout->addWidget(time_);

    connect(open_, &QPushButton::clicked, this, &ReplayBar::chooseFile);
    connect(play_, &QPushButton::clicked, this, [this] {
        if (replay_.playing())
            replay_.pause();
        else
            replay_.play();
    });
    connect(speed_, &QComboBox::currentTextChanged, this,
            [this](QString s) { replay_.setSpeed(s.remove('x').toDouble()); });
    connect(&replay_, &device::ReplaySession::playingChanged, this,
            [this](bool playing) { play_->setText(playing ? "Pause" : "Play"); });
    connect(&replay_, &device::ReplaySession::positionChanged, this, &ReplayBar::showPosition);
    connect(&replay_, &device::ReplaySession::restarted, this, [this] {
        if (replay_.isOpen()) return;  // closed (a live connection took over)
        play_->setEnabled(false);
        timeline_->setEnabled(false);
        time_->setText("no file");
    });
    connect(timeline_, &QSlider::sliderPressed, this, [this] { dragging_ = true; });
    connect(timeline_, &QSlider::sliderReleased, this, [this] {
        dragging_ = false;
        seekToSlider();
    });
    connect(timeline_, &QSlider::actionTriggered, this, [this](int action) {
        // Clicks and keys on the slider (not drags) seek at once, once the slider has moved.
        if (action != QSlider::SliderMove)
            QMetaObject::invokeMethod(this, &ReplayBar::seekToSlider, Qt::QueuedConnection);
    });
}

void ReplayBar::seekToSlider() {
    const double f = timeline_->sliderPosition() / double(kSliderSteps);
    replay_.seek(replay_.startSeconds() + f * (replay_.endSeconds() - replay_.startSeconds()));
}

void ReplayBar::chooseFile() {
    QSettings settings;
    const QString path = QFileDialog::getOpenFileName(
        this, "Open a session to replay", settings.value("replay/dir").toString(),
        "Sessions (*.raw *.csv *.mat *.ulg *.bin *.tlog manifest.json);;All files (*)");
    if (path.isEmpty()) return;
    settings.setValue("replay/dir", QFileInfo(path).absolutePath());
    QString error;
    if (!open(path, &error)) QMessageBox::warning(this, "Replay", error);
}

bool ReplayBar::open(const QString& path, QString* error) {
    try {
        replay_.open(path);
    } catch (const std::exception& e) {
        if (error) *error = e.what();
        return false;
    }
    play_->setEnabled(true);
    timeline_->setEnabled(true);
    showPosition(replay_.positionSeconds());
    emit opened(path);
    return true;
}

void ReplayBar::showPosition(double t) {
    const double start = replay_.startSeconds(), end = replay_.endSeconds();
    if (!dragging_ && end > start) {
        const QSignalBlocker block(timeline_);
        timeline_->setValue(
            static_cast<int>(std::lround((t - start) / (end - start) * kSliderSteps)));
    }
    time_->setText(QString("%1 / %2 s  %3")
                       .arg(t - start, 0, 'f', 1)
                       .arg(end - start, 0, 'f', 1)
                       .arg(QFileInfo(replay_.path()).fileName()));
}

}  // namespace imuwb::views
