# SPDX-License-Identifier: GPL-3.0-or-later
# Flight logs as sessions: the PX4 ULog and ArduPilot DataFlash readers and the MAVLink telemetry log, pure functions of
# the bytes (no Qt).
add_library(imuwb_flightlog STATIC
  src/ulog.cpp
  src/flight_log_session.cpp
  src/log_series.cpp
  src/dataflash.cpp
  src/dataflash_session.cpp
)
target_include_directories(imuwb_flightlog PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(imuwb_flightlog PUBLIC imuwb_estimator imuwb_protocol PRIVATE imuwb_warnings)
