// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// VTK hosted in a QOpenGLWidget (Debian's QVTKOpenGLNativeWidget is built for Qt 5): a
// vtkGenericOpenGLRenderWindow drawing into VTK's own framebuffer, blitted into Qt's
// (../shared/notes/vtk-in-qt6.md has the why of every step). Call
// configureDefaultSurfaceFormat() before the QApplication exists. Redraws come from update(),
// never from Render() in application code.

#include <vtkNew.h>
#include <vtkSmartPointer.h>
#include <QOpenGLWidget>
#include <QTimer>

class vtkGenericOpenGLRenderWindow;
class vtkGenericRenderWindowInteractor;
class vtkRenderer;

namespace imuwb::views {

class VtkView : public QOpenGLWidget {
    Q_OBJECT
  public:
    explicit VtkView(QWidget* parent = nullptr);
    ~VtkView() override;
    // OpenGL 3.2 core, depth buffer, no multisampling (MSAA triples the frame time on llvmpipe).
    static void configureDefaultSurfaceFormat();

    vtkRenderer* renderer() const { return renderer_; }
    vtkGenericOpenGLRenderWindow* renderWindow() const { return window_; }
    double lastRenderMs() const { return last_render_ms_; }

  signals:
    // After each frame: how long it took to draw [ms].
    void frameDrawn(double draw_ms);

  protected:
    // Redraws at most every `interval_ms` after markDirty(): applyPending() first (the
    // subclass turns what its setters stored into the scene), then update(); so a stream of
    // samples never draws per sample.
    void startRedrawTimer(int interval_ms);
    void markDirty() { dirty_ = true; }
    virtual void applyPending() {}
    void initializeGL() override;
    void resizeGL(int w, int h) override;
    void paintGL() override;
    void mousePressEvent(QMouseEvent* e) override;
    void mouseMoveEvent(QMouseEvent* e) override;
    void mouseReleaseEvent(QMouseEvent* e) override;
    void wheelEvent(QWheelEvent* e) override;

  private:
    void finalize();
    vtkNew<vtkGenericOpenGLRenderWindow> window_;
    vtkNew<vtkRenderer> renderer_;
    vtkNew<vtkGenericRenderWindowInteractor> interactor_;
    QMetaObject::Connection destroy_connection_;
    bool painting_ = false;
    double last_render_ms_ = 0.0;
    QTimer redraw_;
    bool dirty_ = false;
};

}  // namespace imuwb::views
