// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// The live 3-D attitude: the board model (resources/models/board.obj, body frame FRD) turned by
// the estimate as a solid with an orange nose cone at its front and its own labelled axes
// (F, R, D), by the reference as a ghost outline drawn 4 % larger (edges, not surfaces: two
// coincident surfaces z-fight, the normal case after calibration), over unlabelled NED world
// axes (red N, green E, blue D), a ground grid and heading marks N E S W, with roll / pitch / yaw
// written in a corner (its font scaled by the screen's device pixel ratio). The scene's coordinates
// are NED themselves (frames.h), the camera's up is -D. set*() only store: the widget redraws at
// the display rate (vtk_view.h's redraw timer, 60 Hz at most), never per sample.

#include <optional>

#include "imuwb/frames.h"
#include "imuwb/views/vtk_view.h"

class vtkActor;
class vtkAxesActor;
class vtkTextActor;

namespace imuwb::views {

class AttitudeView : public VtkView {
    Q_OBJECT
  public:
    // `model_path` an OBJ or STL file; throws std::runtime_error when it cannot be read.
    explicit AttitudeView(const QString& model_path, QWidget* parent = nullptr);
    ~AttitudeView() override;

    void setAttitude(const Quat& body_to_ned);
    void setReference(const std::optional<Quat>& body_to_ned);
    Quat attitude() const { return attitude_; }
    // The default model in the source tree's resources/.
    static QString defaultModelPath();

  private:
    void applyPending() override;
    Quat attitude_ = Quat::Identity();
    std::optional<Quat> reference_;
    vtkActor* solid_ = nullptr;
    vtkActor* ghost_ = nullptr;
    vtkActor* nose_ = nullptr;
    vtkAxesActor* body_axes_ = nullptr;
    vtkTextActor* overlay_ = nullptr;
};

}  // namespace imuwb::views
