# SPDX-License-Identifier: GPL-3.0-or-later
# The calibration wizard's steps without widgets: what the user's samples are collected into,
# the live refits and the hints (views/ shows them). Plain C++ over the calibration library, and
# the flight-log library for what corrected a replayed log's readings.
add_library(imuwb_wizard STATIC
  src/magnetometer_step.cpp
  src/accelerometer_step.cpp
  src/gyroscope_step.cpp
  src/temperature_step.cpp
  src/wizard_result.cpp
  src/corrected_readings.cpp
)
target_include_directories(imuwb_wizard PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(imuwb_wizard PUBLIC imuwb_calibration imuwb_io imuwb_flightlog PRIVATE imuwb_warnings)
