# SPDX-License-Identifier: GPL-3.0-or-later
# Plain C++ (Eigen only): the attitude estimators and the session data model.
add_library(imuwb_estimator STATIC
  src/frames.cpp
  src/imu_sample.cpp
  src/sample_gate.cpp
  src/ekf_model.cpp
  src/attitude_ekf.cpp
  src/gyro_integrator.cpp
  src/filter_factory.cpp
  src/ekf_parameters.cpp
  src/orientation_error.cpp
  src/evaluation.cpp
  src/magnetometer_check.cpp
  src/reference_alignment.cpp
  src/attitude_resampling.cpp
)
target_include_directories(imuwb_estimator PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(imuwb_estimator PUBLIC Eigen3::Eigen PRIVATE imuwb_warnings)
