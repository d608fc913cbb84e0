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

  private:
    void applyPending() override;
    std::vector<Vec3> points_;
    calib::SphereCoverage coverage_;
    std::size_t points_shown_ = 0;
    vtkPolyData* cloud_ = nullptr;
    vtkUnsignedCharArray* cell_colours_ = nullptr;
    vtkPolyData* cells_ = nullptr;
};

}  // namespace imuwb::views
