// SPDX-License-Identifier: GPL-3.0-or-later
#include "imuwb/views/pose_guide.h"

#include <QPainter>
#include <QPainterPath>

#include "imuwb/views/plot_style.h"
#include "imuwb/wizard/accelerometer_step.h"

namespace imuwb::views {

namespace {
// A board seen from the side or from above in a small oblique projection: the body axes'
// directions on screen, with the face's down-axis turned to point down the picture.
struct Projection {
    QPointF axis[3];  // screen vectors of body X, Y, Z
};

// For face "+A down" the board is turned so that body A points down the screen (+y).
Projection projectionFor(int face) {
    const int axis = face / 2;
    const double sign = face % 2 == 0 ? 1.0 : -1.0;
    // Screen basis: down (0, 1), right (1, 0), into the picture (0.45, -0.3).
    const QPointF down(0, 1), right(1, 0), depth(0.45, -0.3);
    Projection p;
    const int other1 = (axis + 1) % 3, other2 = (axis + 2) % 3;
    p.axis[axis] = sign * down;
    p.axis[other1] = right;
    p.axis[other2] = sign * depth;
    return p;
}

void drawArrow(QPainter& g, QPointF from, QPointF to, const QColor& colour) {
    g.setPen(QPen(colour, 2));
    g.drawLine(from, to);
    const QPointF d = to - from;
    const double len = std::hypot(d.x(), d.y());
    if (len < 1e-6) return;
    const QPointF u = d / len, n(-u.y(), u.x());
    QPainterPath head;
    head.moveTo(to);
    head.lineTo(to - 7 * u + 4 * n);
    head.lineTo(to - 7 * u - 4 * n);
    head.closeSubpath();
    g.fillPath(head, colour);
}
}  // namespace

PoseGuide::PoseGuide(QWidget* parent) : QWidget(parent) {
    setMinimumHeight(140);
    setToolTip(
        "the six faces: the board with the named axis pointing down (along gravity); "
        "green when taken");
}

void PoseGuide::setPoses(const std::array<bool, 6>& faces, std::size_t tilted,
                         std::size_t tilted_goal) {
    faces_ = faces;
    tilted_ = tilted;
    tilted_goal_ = tilted_goal;
    update();
}

QString PoseGuide::tiltedText() const {
    return tilted_ < tilted_goal_ ? QString("tilted %1 of %2").arg(tilted_).arg(tilted_goal_)
                                  : QString("tilted: %1 taken").arg(tilted_);
}

void PoseGuide::paintEvent(QPaintEvent*) {
    QPainter g(this);
    g.setRenderHint(QPainter::Antialiasing);
    g.fillRect(rect(), QColor(34, 38, 46));
    const double cell_w = width() / 7.0;
    const double s = std::min(cell_w, height() - 40.0) * 0.28;
    for (int face = 0; face < 7; ++face) {
        const QPointF c(cell_w * (face + 0.5), height() * 0.45);
        const bool done =
            face < 6 ? faces_[static_cast<std::size_t>(face)] : tilted_ >= tilted_goal_;
        g.setPen(QPen(done ? QColor(90, 200, 110) : QColor(150, 150, 160), done ? 3 : 1));
        g.setBrush(Qt::NoBrush);
        g.drawRoundedRect(QRectF(c.x() - cell_w * 0.46, 6, cell_w * 0.92, height() - 12), 6, 6);
        if (face == 6) {
            g.setPen(Qt::lightGray);
            g.drawText(QRectF(c.x() - cell_w / 2, height() - 34, cell_w, 28), Qt::AlignCenter,
                       tiltedText());
            g.save();
            g.translate(c);
            g.rotate(35);
            g.setBrush(QColor(60, 120, 80));
            g.setPen(QPen(Qt::lightGray, 1));
            g.drawRect(QRectF(-s, -s * 0.25, 2 * s, s * 0.5));
            g.restore();
            continue;
        }
        // The board: a flat box, long along X, wide along Y, thin along Z.
        const Projection p = projectionFor(face);
        const double half[3] = {s, 0.6 * s, 0.12 * s};
        QPointF corner[8];
        for (int k = 0; k < 8; ++k) {
            QPointF q = c;
            for (int a = 0; a < 3; ++a) q += ((k >> a) & 1 ? 1.0 : -1.0) * half[a] * p.axis[a];
            corner[k] = q;
        }
        g.setPen(QPen(QColor(200, 200, 210), 1));
        g.setBrush(QColor(60, 120, 80, 200));
        for (int a = 0; a < 3; ++a)
            for (int k = 0; k < 8; ++k)
                if (!((k >> a) & 1)) g.drawLine(corner[k], corner[k | (1 << a)]);
        // The body axes from the centre.
        for (int a = 0; a < 3; ++a) drawArrow(g, c, c + 1.1 * s * p.axis[a], axisColour(a));
        drawArrow(g, QPointF(c.x() + cell_w * 0.36, c.y() - s),
                  QPointF(c.x() + cell_w * 0.36, c.y() + s), QColor(240, 200, 80));
        g.setPen(Qt::lightGray);
        g.drawText(
            QRectF(c.x() - cell_w / 2, height() - 34, cell_w, 28), Qt::AlignCenter,
            QString(wizard::kFaceNames[static_cast<std::size_t>(face)]) + (done ? " \u2713" : ""));
    }
}

}  // namespace imuwb::views
