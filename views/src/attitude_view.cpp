// SPDX-License-Identifier: GPL-3.0-or-later
#include "imuwb/views/attitude_view.h"

#include <vtkActor.h>
#include <vtkAxesActor.h>
#include <vtkBillboardTextActor3D.h>
#include <vtkCamera.h>
#include <vtkCaptionActor2D.h>
#include <vtkConeSource.h>
#include <vtkMatrix4x4.h>
#include <vtkNew.h>
#include <vtkOBJReader.h>
#include <vtkPlaneSource.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkPolyDataNormals.h>
#include <vtkProperty.h>
#include <vtkRenderer.h>
#include <vtkSTLReader.h>
#include <vtkTextActor.h>
#include <vtkTextProperty.h>

#include <QFileInfo>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace imuwb::views {

namespace {

vtkSmartPointer<vtkPolyData> readModel(const QString& path) {
    const std::string file = path.toStdString();
    if (!QFileInfo(path).isReadable())
        throw std::runtime_error(file + ": the 3-D model cannot be read");
    vtkSmartPointer<vtkPolyData> data;
    if (path.endsWith(".stl", Qt::CaseInsensitive)) {
        vtkNew<vtkSTLReader> r;
        r->SetFileName(file.c_str());
        r->Update();
        data = r->GetOutput();
    } else {
        vtkNew<vtkOBJReader> r;
        r->SetFileName(file.c_str());
        r->Update();
        data = r->GetOutput();
    }
    if (!data || data->GetNumberOfPoints() == 0)
        throw std::runtime_error(file + ": no geometry in the 3-D model");
    vtkNew<vtkPolyDataNormals> normals;  // flat-shaded faces need their own normals
    normals->SetInputData(data);
    normals->SetFeatureAngle(30.0);
    normals->Update();
    return normals->GetOutput();
}

vtkSmartPointer<vtkActor> modelActor(vtkPolyData* model, double r, double g, double b,
                                     double opacity) {
    vtkNew<vtkPolyDataMapper> mapper;
    mapper->SetInputData(model);
    auto actor = vtkSmartPointer<vtkActor>::New();
    actor->SetMapper(mapper);
    actor->GetProperty()->SetColor(r, g, b);
    actor->GetProperty()->SetOpacity(opacity);
    actor->GetProperty()->SetSpecular(0.3);
    return actor;
}

// The reference's ghost is this much larger than the board: coincident, the two would share
// every surface and the depth test would pick between them pixel by pixel (speckles).
constexpr double kGhostScale = 1.04;

void setOrientation(vtkProp3D* actor, const Quat& q, double scale = 1.0) {
    const Eigen::Matrix3d c = q.toRotationMatrix() * scale;  // body to NED: the scene's axes
    vtkNew<vtkMatrix4x4> m;
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) m->SetElement(i, j, c(i, j));
    actor->SetUserMatrix(m);
}

}  // namespace

QString AttitudeView::defaultModelPath() {
    return QStringLiteral(IMUWB_RESOURCES_DIR) + "/models/board.obj";
}

AttitudeView::AttitudeView(const QString& model_path, QWidget* parent) : VtkView(parent) {
    const auto model = readModel(model_path);
    vtkRenderer* ren = renderer();
    ren->SetBackground(0.13, 0.15, 0.18);
    auto solid = modelActor(model, 0.15, 0.55, 0.3, 1.0);
    auto ghost = modelActor(model, 0.9, 0.9, 0.95, 0.3);
    ghost->VisibilityOff();
    // An outline, not a surface: coincident with the estimate (the normal case after
    // calibration) two surfaces would z-fight; the edges of a slightly larger box stay visible.
    ghost->GetProperty()->SetRepresentationToWireframe();
    ghost->GetProperty()->SetLineWidth(2.0);
    ghost->GetProperty()->SetOpacity(0.85);
    ghost->GetProperty()->LightingOff();
    // The nose: an orange cone ahead of the board's front edge (+x, FRD), so that heading reads
    // at a glance (the arrow on the top face has the board's own colour).
    vtkNew<vtkConeSource> cone;
    cone->SetCenter(0.62, 0.0, 0.0);
    cone->SetDirection(1.0, 0.0, 0.0);
    cone->SetHeight(0.22);
    cone->SetRadius(0.09);
    cone->SetResolution(24);
    cone->Update();
    auto nose = modelActor(cone->GetOutput(), 1.0, 0.55, 0.1, 1.0);
    // The board's own axes, labelled: forward, right, down.
    vtkNew<vtkAxesActor> body_axes;
    body_axes->SetTotalLength(0.55, 0.42, 0.3);  // inside the world axes' labels
    body_axes->SetXAxisLabelText("F");
    body_axes->SetYAxisLabelText("R");
    body_axes->SetZAxisLabelText("D");
    body_axes->SetShaftTypeToLine();
    body_axes->SetConeRadius(0.25);
    for (vtkCaptionActor2D* c :
         {body_axes->GetXAxisCaptionActor2D(), body_axes->GetYAxisCaptionActor2D(),
          body_axes->GetZAxisCaptionActor2D()}) {
        c->GetCaptionTextProperty()->SetFontSize(12);
        c->GetCaptionTextProperty()->SetItalic(false);
        c->GetCaptionTextProperty()->SetColor(1.0, 0.75, 0.4);  // the board's, not the world's
    }
    ren->AddActor(solid);
    ren->AddActor(nose);
    ren->AddActor(body_axes);
    ren->AddActor(ghost);
    solid_ = solid;
    ghost_ = ghost;
    nose_ = nose;
    body_axes_ = body_axes;

    // World axes: N, E, D, unlabelled. Labelled, their N and D sat on the board's F and D
    // whenever the board was near level and north (a new user's walk: "F/R/D overlap N/D");
    // the earth's directions are named by the heading marks at the ground's edge, and down by
    // the ground.
    vtkNew<vtkAxesActor> axes;
    axes->SetTotalLength(0.9, 0.9, 0.9);
    axes->AxisLabelsOff();
    axes->SetShaftTypeToCylinder();
    axes->SetCylinderRadius(0.01);
    ren->AddActor(axes);

    // The ground, 0.5 below the board (down is +z), as a grid.
    vtkNew<vtkPlaneSource> plane;
    plane->SetOrigin(-2.0, -2.0, 0.5);
    plane->SetPoint1(2.0, -2.0, 0.5);
    plane->SetPoint2(-2.0, 2.0, 0.5);
    plane->SetResolution(16, 16);
    vtkNew<vtkPolyDataMapper> grid_mapper;
    grid_mapper->SetInputConnection(plane->GetOutputPort());
    vtkNew<vtkActor> grid;
    grid->SetMapper(grid_mapper);
    grid->GetProperty()->SetRepresentationToWireframe();
    grid->GetProperty()->SetColor(0.4, 0.45, 0.5);
    grid->GetProperty()->LightingOff();
    ren->AddActor(grid);

    // Heading marks on the ground.
    const std::pair<const char*, double> marks[] = {
        {"N", 0.0}, {"E", 90.0}, {"S", 180.0}, {"W", 270.0}};
    for (const auto& [label, deg] : marks) {
        vtkNew<vtkBillboardTextActor3D> t;
        t->SetInput(label);
        const double a = deg * std::numbers::pi / 180.0;
        t->SetPosition(1.8 * std::cos(a), 1.8 * std::sin(a), 0.5);
        t->GetTextProperty()->SetFontSize(20);
        t->GetTextProperty()->SetColor(0.95, 0.8, 0.3);
        t->GetTextProperty()->SetJustificationToCentered();
        ren->AddActor(t);
    }

    vtkNew<vtkTextActor> overlay;
    // VTK sizes text in device pixels: at a scale factor of 2 it would be half as large.
    overlay->GetTextProperty()->SetFontSize(
        static_cast<int>(std::lround(16.0 * std::max(1.0, devicePixelRatioF()))));
    overlay->GetTextProperty()->SetFontFamilyToCourier();
    overlay->GetTextProperty()->SetColor(0.95, 0.95, 0.95);
    overlay->SetPosition(10, 10);
    ren->AddActor2D(overlay);
    overlay_ = overlay;

    // Behind the board and above it, looking forward and down; up is -D.
    vtkCamera* cam = ren->GetActiveCamera();
    cam->SetPosition(-2.6, -1.6, -1.5);
    cam->SetFocalPoint(0.0, 0.0, 0.15);
    cam->SetViewUp(0.0, 0.0, -1.0);
    ren->ResetCameraClippingRange();

    startRedrawTimer(16);
    applyPending();
}

AttitudeView::~AttitudeView() = default;

void AttitudeView::setAttitude(const Quat& q) {
    if (!q.coeffs().allFinite() || isMissing(q)) return;
    attitude_ = q.normalized();
    markDirty();
}

void AttitudeView::setReference(const std::optional<Quat>& q) {
    reference_ = q && q->coeffs().allFinite() && !isMissing(*q) ? std::optional(q->normalized())
                                                                : std::nullopt;
    markDirty();
}

void AttitudeView::applyPending() {
    setOrientation(solid_, attitude_);
    setOrientation(nose_, attitude_);
    setOrientation(body_axes_, attitude_);
    ghost_->SetVisibility(reference_.has_value());
    if (reference_) setOrientation(ghost_, *reference_, kGhostScale);
    const EulerZyx e = eulerFromQuat(attitude_);
    constexpr double deg = 180.0 / std::numbers::pi;
    char text[96];
    std::snprintf(text, sizeof text, "roll  %7.2f deg\npitch %7.2f deg\nyaw   %7.2f deg",
                  e.roll_rad * deg, e.pitch_rad * deg, e.yaw_rad * deg);
    overlay_->SetInput(text);
}

}  // namespace imuwb::views
