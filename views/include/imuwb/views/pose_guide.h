// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// The accelerometer step's pose guide: a picture of the board for each of the six faces
// (which axis points down, the arrow showing gravity), ticked when taken, and the count of
// tilted poses. Painted with QPainter; the data comes from accelerometer_step.h.

#include <QWidget>
#include <array>

namespace imuwb::views {

class PoseGuide : public QWidget {
    Q_OBJECT
  public:
    explicit PoseGuide(QWidget* parent = nullptr);
    void setPoses(const std::array<bool, 6>& faces_done, std::size_t tilted,
                  std::size_t tilted_goal);
    QSize sizeHint() const override { return {560, 150}; }
    // Under the tilted cell: "tilted 2 of 6" while poses are missing, "tilted: 8 taken" once
    // the goal is met (never "8/6").
    QString tiltedText() const;

  protected:
    void paintEvent(QPaintEvent*) override;

  private:
    std::array<bool, 6> faces_{};
    std::size_t tilted_ = 0, tilted_goal_ = 6;
};

}  // namespace imuwb::views
