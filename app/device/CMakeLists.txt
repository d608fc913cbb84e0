# SPDX-License-Identifier: GPL-3.0-or-later
# The device link: the serial port in its own thread (Qt), the pipeline every byte source goes
# through, recording. No widgets.
find_package(Qt6 6.4 REQUIRED COMPONENTS Core SerialPort Concurrent)
add_library(imuwb_device STATIC
  src/sample_clock.cpp
  src/link_pipeline.cpp
  src/recorder.cpp
  src/serial_link.cpp
  src/live_session.cpp
  src/filter_bank.cpp
  src/calibration_echo.cpp
  src/raw_replay.cpp
  src/replay_session.cpp
  src/demo_board.cpp
  src/reference_device.cpp
  src/bench_connections.cpp
  include/imuwb/device/reference_device.h
  include/imuwb/device/bench_connections.h
  include/imuwb/device/demo_board.h
  include/imuwb/device/replay_session.h
  include/imuwb/device/filter_bank.h
  include/imuwb/device/serial_link.h
  include/imuwb/device/live_session.h
)
set_target_properties(imuwb_device PROPERTIES AUTOMOC ON)
target_include_directories(imuwb_device PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(imuwb_device PUBLIC imuwb_protocol imuwb_io imuwb_estimator imuwb_calibration Qt6::Core Qt6::SerialPort Qt6::Concurrent
  PRIVATE imuwb_warnings)
