// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// The calibration wizard's 3-D magnetometer view: the samples corrected by the current fit and
// divided by the field (magnetometer_step.h), so that a good fit puts them on the unit sphere
// drawn with them, and the sphere's 100 coverage cells (sphere_coverage.h) coloured from grey
// (empty) to green (three samples or more) as they fill. Axes in the board's frame. Redrawn at
// most 10 times a second.

#include <array>
#include <vector>

#include "imuwb/calib/sphere_coverage.h"
#include "imuwb/views/vtk_view.h"

class vtkPoints;
class vtkPolyData;
class vtkUnsignedCharArray;

namespace imuwb::views {

class MagnetometerCloudView : public VtkView {
    Q_OBJECT
  public:
    explicit MagnetometerCloudView(QWidget* parent = nullptr);
    ~MagnetometerCloudView() override;
    void setCloud(const std::vector<Vec3>& points, const calib::SphereCoverage& coverage);
    // The number of points and of filled cells drawn (for tests).
    std::size_t pointsShown() const { return points_shown_; }

  protected:
    void resizeGL(int w, int h) override;

  private:
    void applyPending() override;
    // Moves the camera along its line of sight until a sphere of `content_radius_` (the unit
    // sphere, the axes and their labels, or the farthest sample when a raw cloud is larger)
    // fits the narrower of the view's two angles; the user's orbit direction is kept.
    void fitCamera();
    double content_radius_ = 0.0;
    std::vector<Vec3> points_;
    calib::SphereCoverage coverage_;
    std::size_t points_shown_ = 0;
    vtkPolyData* cloud_ = nullptr;
    vtkUnsignedCharArray* cell_colours_ = nullptr;
    vtkPolyData* cells_ = nullptr;
};

}  // namespace imuwb::views
