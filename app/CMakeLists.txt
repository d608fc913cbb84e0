# SPDX-License-Identifier: GPL-3.0-or-later
# Non-widget Qt code: session files and importers, the CLI (and, later, device link and GUI).
find_package(Qt6 6.4 REQUIRED COMPONENTS Core)
find_package(nlohmann_json 3 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(MATIO REQUIRED IMPORTED_TARGET matio)
find_package(ZLIB REQUIRED)

add_library(imuwb_io STATIC
  core/src/atomic_file.cpp
  core/src/board_id.cpp
  core/src/session_csv.cpp
  core/src/broad_dataset.cpp
  core/src/session_loader.cpp
  core/src/session_manifest.cpp
  core/src/device_alignment.cpp
  core/src/truth_json.cpp
  core/src/estimate_csv.cpp
  core/src/text_log.cpp
  core/src/calibration_json.cpp
  core/src/calibration_exports.cpp
)
target_include_directories(imuwb_io PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/core/include)
target_link_libraries(imuwb_io
  PUBLIC imuwb_estimator imuwb_simulation imuwb_calibration imuwb_flightlog imuwb_protocol Qt6::Core
         nlohmann_json::nlohmann_json
  PRIVATE PkgConfig::MATIO ZLIB::ZLIB imuwb_warnings)

add_subdirectory(device)
add_subdirectory(wizard)
add_subdirectory(registry)

add_executable(imuwb_cli
  cli/main.cpp
  cli/cli_support.cpp
  cli/command_simulate.cpp
  cli/command_estimate.cpp
  cli/command_evaluate.cpp
  cli/command_bench.cpp
  cli/command_demo.cpp
  cli/command_convert.cpp
  cli/command_calibrate.cpp
  cli/calibration_report.cpp
  cli/command_compare.cpp
  cli/command_export.cpp
  cli/command_board.cpp
  cli/command_align.cpp
  cli/command_boards.cpp
  cli/simulated_reference.cpp
  cli/command_record.cpp
  cli/device_recording.cpp
  cli/command_info.cpp
)
set_target_properties(imuwb_cli PROPERTIES OUTPUT_NAME imu-workbench-cli)
target_link_libraries(imuwb_cli PRIVATE imuwb_io imuwb_protocol imuwb_device imuwb_registry imuwb_calibration nlohmann_json::nlohmann_json imuwb_warnings)

# The GUI (widgets from views/).
add_executable(imuwb_gui gui/main.cpp gui/event_timing.cpp)
set_target_properties(imuwb_gui PROPERTIES OUTPUT_NAME imu-workbench)
target_link_libraries(imuwb_gui PRIVATE imuwb_views imuwb_device imuwb_warnings)
add_dependencies(imuwb_gui imuwb_cli)
