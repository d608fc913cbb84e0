# SPDX-License-Identifier: GPL-3.0-or-later
# Plain C++ (Eigen; Ceres for the fits): calibration models, profiles and, later, the fits.
find_package(Ceres 2.1 REQUIRED)
# The bootstrap's replicates are fitted on every core (src/parallel_for.h).
find_package(Threads REQUIRED)
add_library(imuwb_calibration STATIC
  src/calibration_profile.cpp
  src/sphere_coverage.cpp
  src/magnetometer_fit.cpp
  src/still_detection.cpp
  src/accelerometer_fit.cpp
  src/allan_deviation.cpp
  src/gyro_noise_fit.cpp
  src/gauss_markov_likelihood.cpp
  src/gyro_bias_fit.cpp
  src/fit_statistics.cpp
  src/gyro_scale_fit.cpp
  src/magnetometer_alignment.cpp
  src/bias_autocorrelation.cpp
  src/profile_comparison.cpp
  src/calibration_run.cpp
  src/ekf_gyro_noise.cpp
  src/board_rotation.cpp
  src/thermal_fit.cpp
  src/clock_alignment.cpp
  src/mounting_alignment.cpp
)
target_include_directories(imuwb_calibration PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(imuwb_calibration PUBLIC imuwb_estimator PRIVATE Ceres::ceres Threads::Threads imuwb_warnings)
