# SPDX-License-Identifier: GPL-3.0-or-later
# Plain C++ (Eigen only): trajectories, sensor error models and the session simulator.
add_library(imuwb_simulation STATIC
  src/trajectory.cpp
  src/multirotor_flight.cpp
  src/sensor_model.cpp
  src/simulator.cpp
)
target_include_directories(imuwb_simulation PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(imuwb_simulation PUBLIC imuwb_estimator PRIVATE imuwb_calibration imuwb_warnings)
