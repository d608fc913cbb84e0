// SPDX-License-Identifier: GPL-3.0-or-later
#include "imuwb/views/magnetometer_cloud_view.h"

#include <vtkActor.h>
#include <vtkAxesActor.h>
#include <vtkCamera.h>
#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkNew.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>
#include <vtkRenderer.h>
#include <vtkUnsignedCharArray.h>
#include <vtkVertexGlyphFilter.h>

#include <cmath>
#include <numbers>

namespace imuwb::views {

namespace {
// The axes (1.4 long) and their labels, which stand out a little past the tips.
constexpr double kAxesRadius = 1.4 * 1.07;

// Each coverage cell as a patch of the unit sphere, a few quads per cell so it looks round.
constexpr int kSub = 3;

vtkSmartPointer<vtkPolyData> coverageCells() {
    vtkNew<vtkPoints> points;
    vtkNew<vtkCellArray> quads;
    for (int cell = 0; cell < calib::SphereCoverage::kCells; ++cell) {
        const calib::SphereCellBounds b = calib::sphereCellBounds(cell);
        for (int i = 0; i < kSub; ++i)
            for (int j = 0; j < kSub; ++j) {
                vtkIdType ids[4];
                const int corners[4][2] = {{i, j}, {i + 1, j}, {i + 1, j + 1}, {i, j + 1}};
                for (int k = 0; k < 4; ++k) {
                    const double z = b.z_low + (b.z_high - b.z_low) * corners[k][0] / kSub;
                    const double lon =
                        b.lon_low_rad + (b.lon_high_rad - b.lon_low_rad) * corners[k][1] / kSub;
                    const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
                    ids[k] = points->InsertNextPoint(r * std::cos(lon), r * std::sin(lon), z);
                }
                quads->InsertNextCell(4, ids);
            }
    }
    auto data = vtkSmartPointer<vtkPolyData>::New();
    data->SetPoints(points);
    data->SetPolys(quads);
    vtkNew<vtkUnsignedCharArray> colours;
    colours->SetNumberOfComponents(3);
    colours->SetNumberOfTuples(quads->GetNumberOfCells());
    data->GetCellData()->SetScalars(colours);
    return data;
}
}  // namespace

MagnetometerCloudView::MagnetometerCloudView(QWidget* parent) : VtkView(parent) {
    vtkRenderer* ren = renderer();
    ren->SetBackground(0.13, 0.15, 0.18);

    auto cells = coverageCells();
    cells_ = cells;
    cell_colours_ = vtkUnsignedCharArray::SafeDownCast(cells->GetCellData()->GetScalars());
    vtkNew<vtkPolyDataMapper> cell_mapper;
    cell_mapper->SetInputData(cells);
    vtkNew<vtkActor> sphere;
    sphere->SetMapper(cell_mapper);
    sphere->GetProperty()->SetOpacity(0.45);
    sphere->GetProperty()->EdgeVisibilityOn();
    sphere->GetProperty()->SetEdgeColor(0.25, 0.28, 0.32);
    ren->AddActor(sphere);

    auto cloud = vtkSmartPointer<vtkPolyData>::New();
    cloud->SetPoints(vtkNew<vtkPoints>());
    cloud_ = cloud;
    vtkNew<vtkVertexGlyphFilter> glyphs;
    glyphs->SetInputData(cloud);
    vtkNew<vtkPolyDataMapper> cloud_mapper;
    cloud_mapper->SetInputConnection(glyphs->GetOutputPort());
    vtkNew<vtkActor> dots;
    dots->SetMapper(cloud_mapper);
    dots->GetProperty()->SetColor(1.0, 0.85, 0.3);
    dots->GetProperty()->SetPointSize(3.0);
    ren->AddActor(dots);
    cloud->Register(nullptr);  // kept past the smart pointer for updates; released below
    cells->Register(nullptr);

    vtkNew<vtkAxesActor> axes;
    axes->SetTotalLength(1.4, 1.4, 1.4);
    axes->SetShaftTypeToCylinder();
    axes->SetCylinderRadius(0.008);
    ren->AddActor(axes);

    vtkCamera* cam = ren->GetActiveCamera();
    cam->SetPosition(-3.2, -2.2, -2.0);
    cam->SetFocalPoint(0.0, 0.0, 0.0);
    cam->SetViewUp(0.0, 0.0, -1.0);
    content_radius_ = kAxesRadius;
    fitCamera();

    startRedrawTimer(100);
    applyPending();
}

MagnetometerCloudView::~MagnetometerCloudView() {
    cloud_->UnRegister(nullptr);
    cells_->UnRegister(nullptr);
}

void MagnetometerCloudView::resizeGL(int w, int h) {
    VtkView::resizeGL(w, h);
    fitCamera();
}

void MagnetometerCloudView::fitCamera() {
    vtkCamera* cam = renderer()->GetActiveCamera();
    double position[3], focal[3];
    cam->GetPosition(position);
    cam->GetFocalPoint(focal);
    Vec3 direction(position[0] - focal[0], position[1] - focal[1], position[2] - focal[2]);
    if (direction.norm() < 1e-9) direction = Vec3(-3.2, -2.2, -2.0);
    direction.normalize();
    // A sphere of radius R seen from distance d spans the half-angle asin(R / d); the view's
    // vertical half-angle is the camera's view angle / 2, its horizontal one
    // atan(tan(vertical) * width / height).
    const double aspect = height() > 0 ? static_cast<double>(width()) / height() : 1.0;
    const double vertical = cam->GetViewAngle() * std::numbers::pi / 360.0;
    const double horizontal = std::atan(std::tan(vertical) * aspect);
    const double half_angle = std::min(vertical, horizontal);
    const double distance = 1.04 * content_radius_ / std::sin(half_angle);
    cam->SetPosition(focal[0] + distance * direction.x(), focal[1] + distance * direction.y(),
                     focal[2] + distance * direction.z());
    renderer()->ResetCameraClippingRange();
    markDirty();
}

void MagnetometerCloudView::setCloud(const std::vector<Vec3>& points,
                                     const calib::SphereCoverage& coverage) {
    points_ = points;
    coverage_ = coverage;
    markDirty();
}

void MagnetometerCloudView::applyPending() {
    vtkNew<vtkPoints> p;
    p->SetNumberOfPoints(static_cast<vtkIdType>(points_.size()));
    for (std::size_t i = 0; i < points_.size(); ++i)
        p->SetPoint(static_cast<vtkIdType>(i), points_[i].x(), points_[i].y(), points_[i].z());
    cloud_->SetPoints(p);
    cloud_->Modified();
    // A raw cloud (before the first fit) can stand far off the unit sphere: it stays in view,
    // but a single wild sample does not shrink the rest (capped at 3 field radii).
    double farthest = kAxesRadius;
    for (const Vec3& v : points_)
        if (v.allFinite()) farthest = std::max(farthest, std::min(v.norm(), 3.0));
    if (std::abs(farthest - content_radius_) > 0.1 * content_radius_) {
        content_radius_ = farthest;
        fitCamera();
    }
    points_shown_ = points_.size();
    for (int cell = 0; cell < calib::SphereCoverage::kCells; ++cell) {
        const int n = coverage_.counts[static_cast<std::size_t>(cell)];
        const double fill = std::min(1.0, n / 3.0);
        const unsigned char rgb[3] = {static_cast<unsigned char>(90 - 50 * fill),
                                      static_cast<unsigned char>(95 + 110 * fill),
                                      static_cast<unsigned char>(105 - 35 * fill)};
        for (int k = 0; k < kSub * kSub; ++k)
            cell_colours_->SetTypedTuple(cell * kSub * kSub + k, rgb);
    }
    cell_colours_->Modified();
    cells_->Modified();
}

}  // namespace imuwb::views
