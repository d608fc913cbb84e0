// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// The replay controls: open a file (a recording, a session CSV, a BROAD trial, a ULog or a
// telemetry log), play / pause, the speed, and the timeline slider with the time; the data
// path is replay_session.h.

#include <QWidget>

class QComboBox;
class QLabel;
class QPushButton;
class QSlider;

namespace imuwb::device {
class ReplaySession;
}

namespace imuwb::views {

class ReplayBar : public QWidget {
    Q_OBJECT
  public:
    explicit ReplayBar(device::ReplaySession& replay, QWidget* parent = nullptr);
    // Opens the file and shows it; false with the reason when it cannot be read.
    bool open(const QString& path, QString* error = nullptr);
    void chooseFile();

  signals:
    void opened(const QString& path);

  private:
    void showPosition(double t_s);
    void seekToSlider();
    device::ReplaySession& replay_;
    QPushButton *open_ = nullptr, *play_ = nullptr;
    QComboBox* speed_ = nullptr;
    QSlider* timeline_ = nullptr;
    QLabel* time_ = nullptr;
    bool dragging_ = false;
};

}  // namespace imuwb::views
