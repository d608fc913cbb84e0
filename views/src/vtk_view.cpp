// SPDX-License-Identifier: GPL-3.0-or-later
#include "imuwb/views/vtk_view.h"

#include <vtkCallbackCommand.h>
#include <vtkCommand.h>
#include <vtkGenericOpenGLRenderWindow.h>
#include <vtkGenericRenderWindowInteractor.h>
#include <vtkInteractorStyleTrackballCamera.h>
#include <vtkOpenGLState.h>
#include <vtkRenderer.h>
#include <QElapsedTimer>
#include <QMouseEvent>
#include <QOpenGLContext>
#include <QOpenGLExtraFunctions>
#include <QSurfaceFormat>
#include <QWheelEvent>

namespace imuwb::views {

void VtkView::configureDefaultSurfaceFormat() {
    QSurfaceFormat f;
    f.setRenderableType(QSurfaceFormat::OpenGL);
    f.setVersion(3, 2);
    f.setProfile(QSurfaceFormat::CoreProfile);
    f.setDepthBufferSize(24);
    f.setStencilBufferSize(8);
    f.setSamples(0);
    QSurfaceFormat::setDefaultFormat(f);
}

VtkView::VtkView(QWidget* parent) : QOpenGLWidget(parent) {
    window_->SetMultiSamples(0);
    window_->SetFrameBlitModeToNoBlit();
    window_->SetReadyForRendering(false);
    window_->AddRenderer(renderer_);
    interactor_->SetRenderWindow(window_);
    vtkNew<vtkInteractorStyleTrackballCamera> style;
    interactor_->SetInteractorStyle(style);
    interactor_->EnableRenderOff();  // redraws go through update()

    auto makeCurrent = vtkSmartPointer<vtkCallbackCommand>::New();
    makeCurrent->SetClientData(this);
    makeCurrent->SetCallback([](vtkObject*, unsigned long, void* self, void*) {
        // Not QOpenGLWidget::makeCurrent(): it re-binds Qt's framebuffer behind VTK's cache.
        auto* v = static_cast<VtkView*>(self);
        if (v->context()) v->context()->makeCurrent(v->context()->surface());
    });
    window_->AddObserver(vtkCommand::WindowMakeCurrentEvent, makeCurrent);
    auto isCurrent = vtkSmartPointer<vtkCallbackCommand>::New();
    isCurrent->SetClientData(this);
    isCurrent->SetCallback([](vtkObject*, unsigned long, void* self, void* answer) {
        auto* v = static_cast<VtkView*>(self);
        *static_cast<bool*>(answer) =
            v->context() && QOpenGLContext::currentContext() == v->context() &&
            v->context()->surface() == QOpenGLContext::currentContext()->surface();
    });
    window_->AddObserver(vtkCommand::WindowIsCurrentEvent, isCurrent);
    auto frame = vtkSmartPointer<vtkCallbackCommand>::New();
    frame->SetClientData(this);
    frame->SetCallback([](vtkObject*, unsigned long, void* self, void*) {
        auto* v = static_cast<VtkView*>(self);
        if (!v->painting_) v->update();
    });
    window_->AddObserver(vtkCommand::WindowFrameEvent, frame);
}

VtkView::~VtkView() {
    // aboutToBeDestroyed fires inside ~QOpenGLWidget, when this object is half gone.
    QObject::disconnect(destroy_connection_);
    if (context()) {
        QOpenGLWidget::makeCurrent();
        finalize();
        doneCurrent();
    }
}

void VtkView::finalize() {
    window_->Finalize();
    window_->SetReadyForRendering(false);
}

void VtkView::startRedrawTimer(int interval_ms) {
    redraw_.setInterval(interval_ms);
    connect(&redraw_, &QTimer::timeout, this, [this] {
        if (!dirty_) return;
        dirty_ = false;
        applyPending();
        update();
    });
    redraw_.start();
}

void VtkView::initializeGL() {
    destroy_connection_ = connect(context(), &QOpenGLContext::aboutToBeDestroyed, this, [this] {
        QOpenGLWidget::makeCurrent();
        finalize();
        doneCurrent();
    });
    window_->GetState()->Reset();
    window_->SetOwnContext(0);
    window_->SetReadyForRendering(true);
    window_->OpenGLInitContext();
    const double dpr = devicePixelRatioF();
    window_->SetSize(static_cast<int>(width() * dpr), static_cast<int>(height() * dpr));
    interactor_->Initialize();
    interactor_->SetSize(window_->GetSize());
}

void VtkView::resizeGL(int w, int h) {
    const double dpr = devicePixelRatioF();
    window_->SetSize(static_cast<int>(w * dpr), static_cast<int>(h * dpr));
    interactor_->SetSize(window_->GetSize());
}

void VtkView::paintGL() {
    QElapsedTimer timer;
    timer.start();
    painting_ = true;
    vtkOpenGLState* state = window_->GetState();
    state->Reset();
    state->Push();
    window_->Render();
    context()->makeCurrent(context()->surface());
    QOpenGLExtraFunctions* gl = context()->extraFunctions();
    gl->glBindFramebuffer(GL_DRAW_FRAMEBUFFER, defaultFramebufferObject());
    const GLenum buffer = GL_COLOR_ATTACHMENT0;
    gl->glDrawBuffers(1, &buffer);
    if (gl->glIsEnabled(GL_SCISSOR_TEST)) gl->glDisable(GL_SCISSOR_TEST);
    const int* size = window_->GetSize();
    const double dpr = devicePixelRatioF();
    window_->BlitDisplayFramebuffer(
        0, 0, 0, size[0], size[1], 0, 0, static_cast<int>(width() * dpr),
        static_cast<int>(height() * dpr), GL_COLOR_BUFFER_BIT, GL_LINEAR);
    // Qt composes the widget with its alpha: make it opaque.
    gl->glColorMask(GL_FALSE, GL_FALSE, GL_FALSE, GL_TRUE);
    gl->glClearColor(0.0f, 0.0f, 0.0f, 1.0f);
    gl->glClear(GL_COLOR_BUFFER_BIT);
    gl->glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
    state->Pop();
    painting_ = false;
    last_render_ms_ = static_cast<double>(timer.nsecsElapsed()) * 1e-6;
    emit frameDrawn(last_render_ms_);
}

namespace {
void setPosition(vtkGenericRenderWindowInteractor* i, const QPointF& p, int height, double dpr,
                 QInputEvent* e) {
    i->SetEventInformationFlipY(static_cast<int>(p.x() * dpr), static_cast<int>(p.y() * dpr),
                                (e->modifiers() & Qt::ControlModifier) ? 1 : 0,
                                (e->modifiers() & Qt::ShiftModifier) ? 1 : 0);
    (void)height;
}
}  // namespace

void VtkView::mousePressEvent(QMouseEvent* e) {
    setPosition(interactor_, e->position(), height(), devicePixelRatioF(), e);
    if (e->button() == Qt::LeftButton) interactor_->LeftButtonPressEvent();
    if (e->button() == Qt::RightButton) interactor_->RightButtonPressEvent();
    if (e->button() == Qt::MiddleButton) interactor_->MiddleButtonPressEvent();
    update();
}

void VtkView::mouseMoveEvent(QMouseEvent* e) {
    setPosition(interactor_, e->position(), height(), devicePixelRatioF(), e);
    interactor_->MouseMoveEvent();
    update();
}

void VtkView::mouseReleaseEvent(QMouseEvent* e) {
    setPosition(interactor_, e->position(), height(), devicePixelRatioF(), e);
    if (e->button() == Qt::LeftButton) interactor_->LeftButtonReleaseEvent();
    if (e->button() == Qt::RightButton) interactor_->RightButtonReleaseEvent();
    if (e->button() == Qt::MiddleButton) interactor_->MiddleButtonReleaseEvent();
    update();
}

void VtkView::wheelEvent(QWheelEvent* e) {
    setPosition(interactor_, e->position(), height(), devicePixelRatioF(), e);
    if (e->angleDelta().y() > 0)
        interactor_->MouseWheelForwardEvent();
    else if (e->angleDelta().y() < 0)
        interactor_->MouseWheelBackwardEvent();
    update();
}

}  // namespace imuwb::views
