# SPDX-License-Identifier: GPL-3.0-or-later
# Widgets only, no algorithms: the 3-D attitude view (VTK in a QOpenGLWidget, see
# ../shared/notes/vtk-in-qt6.md), the plots, the filter panel, the replay bar and the
# calibration wizard (its collecting and fitting is app/wizard's).
find_package(Qt6 6.4 REQUIRED COMPONENTS Widgets OpenGLWidgets PrintSupport Concurrent Svg)
find_package(QCustomPlotQt6 REQUIRED)
find_package(VTK 9.1 REQUIRED COMPONENTS
  RenderingOpenGL2 RenderingCore RenderingFreeType RenderingAnnotation FiltersSources
  FiltersCore FiltersGeneral InteractionStyle CommonCore IOGeometry)
add_library(imuwb_views STATIC
  src/vtk_view.cpp
  src/attitude_view.cpp
  src/attitude_plots.cpp
  src/plot_style.cpp
  src/sensor_plots.cpp
  include/imuwb/views/sensor_plots.h
  src/main_window.cpp
  src/main_window_layouts.cpp
  src/reference_panel.cpp
  src/boards_window.cpp
  src/bench_panel.cpp
  include/imuwb/views/bench_panel.h
  include/imuwb/views/boards_window.h
  include/imuwb/views/reference_panel.h
  include/imuwb/views/main_window.h
  include/imuwb/views/attitude_plots.h
  include/imuwb/views/vtk_view.h
  include/imuwb/views/attitude_view.h
  src/filter_panel.cpp
  include/imuwb/views/filter_panel.h
  src/replay_bar.cpp
  include/imuwb/views/replay_bar.h
  src/magnetometer_cloud_view.cpp
  include/imuwb/views/magnetometer_cloud_view.h
  src/pose_guide.cpp
  include/imuwb/views/pose_guide.h
  src/allan_plot.cpp
  src/thermal_plot.cpp
  include/imuwb/views/allan_plot.h
  include/imuwb/views/thermal_plot.h
  src/calibration_wizard.cpp
  include/imuwb/views/calibration_wizard.h
)
set_target_properties(imuwb_views PROPERTIES AUTOMOC ON)
target_include_directories(imuwb_views PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_definitions(imuwb_views PRIVATE IMUWB_RESOURCES_DIR="${PROJECT_SOURCE_DIR}/resources"
                           IMUWB_VERSION="${PROJECT_VERSION}")
target_link_libraries(imuwb_views PUBLIC imuwb_estimator imuwb_device imuwb_wizard imuwb_registry Qt6::Widgets Qt6::OpenGLWidgets Qt6::Concurrent Qt6::Svg
  QCustomPlotQt6::QCustomPlotQt6 ${VTK_LIBRARIES}
  PRIVATE imuwb_warnings)
vtk_module_autoinit(TARGETS imuwb_views MODULES ${VTK_LIBRARIES})
