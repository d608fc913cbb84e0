# SPDX-License-Identifier: GPL-3.0-or-later
# Labels: unit (one library, fast), integration (several parts or real data), gui, fuzz.
include(GoogleTest)

function(imuwb_gtest name label)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE GTest::gtest_main imuwb_warnings)
  target_compile_definitions(${name} PRIVATE IMUWB_SHARED_DIR="${IMUWB_SHARED_DIR}")
  gtest_discover_tests(${name} PROPERTIES LABELS ${label} DISCOVERY_TIMEOUT 60)
endfunction()

imuwb_gtest(test_frames unit estimator/test_frames.cpp)
target_link_libraries(test_frames PRIVATE imuwb_estimator)

imuwb_gtest(test_ekf_model unit estimator/test_ekf_model.cpp)
target_link_libraries(test_ekf_model PRIVATE imuwb_estimator)

imuwb_gtest(test_ekf_reference unit estimator/test_ekf_reference.cpp)
target_link_libraries(test_ekf_reference PRIVATE imuwb_estimator imuwb_simulation)

# The update's kernel is private to estimator/ (src/batch_update.h).
imuwb_gtest(test_batch_update unit estimator/test_batch_update.cpp)
target_link_libraries(test_batch_update PRIVATE imuwb_estimator)
target_include_directories(test_batch_update PRIVATE ${PROJECT_SOURCE_DIR}/estimator/src)

imuwb_gtest(test_filters unit estimator/test_filters.cpp estimator/test_bad_input.cpp)
target_link_libraries(test_filters PRIVATE imuwb_estimator imuwb_simulation)

imuwb_gtest(test_simulator unit estimator/test_simulator.cpp)
target_link_libraries(test_simulator PRIVATE imuwb_simulation)

imuwb_gtest(test_magnetometer_fit unit calibration/test_magnetometer_fit.cpp)
target_link_libraries(test_magnetometer_fit PRIVATE imuwb_calibration imuwb_simulation)
target_include_directories(test_magnetometer_fit PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support)

imuwb_gtest(test_accelerometer_fit unit calibration/test_accelerometer_fit.cpp)
target_link_libraries(test_accelerometer_fit PRIVATE imuwb_calibration imuwb_simulation)

imuwb_gtest(test_gyro_noise unit calibration/test_gyro_noise.cpp)
target_link_libraries(test_gyro_noise PRIVATE imuwb_calibration imuwb_simulation)

imuwb_gtest(test_thermal_fit unit calibration/test_thermal_fit.cpp)
target_link_libraries(test_thermal_fit PRIVATE imuwb_calibration imuwb_simulation)

imuwb_gtest(test_board_rotation unit calibration/test_board_rotation.cpp)
target_link_libraries(test_board_rotation PRIVATE imuwb_calibration imuwb_simulation)

imuwb_gtest(test_turn_on_bias unit calibration/test_turn_on_bias.cpp)
target_link_libraries(test_turn_on_bias PRIVATE imuwb_calibration imuwb_simulation)
target_include_directories(test_turn_on_bias PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support)

imuwb_gtest(test_gyro_scale_fit unit calibration/test_gyro_scale_fit.cpp)
target_link_libraries(test_gyro_scale_fit PRIVATE imuwb_calibration imuwb_simulation)

imuwb_gtest(test_magnetometer_alignment unit calibration/test_magnetometer_alignment.cpp)
target_link_libraries(test_magnetometer_alignment PRIVATE imuwb_calibration imuwb_simulation)
target_include_directories(test_magnetometer_alignment PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support)

imuwb_gtest(test_bias_autocorrelation unit calibration/test_bias_autocorrelation.cpp)
target_link_libraries(test_bias_autocorrelation PRIVATE imuwb_calibration)
target_include_directories(test_bias_autocorrelation PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support)
imuwb_gtest(test_gauss_markov_likelihood unit calibration/test_gauss_markov_likelihood.cpp)
target_link_libraries(test_gauss_markov_likelihood PRIVATE imuwb_calibration)
target_include_directories(test_gauss_markov_likelihood PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support)

imuwb_gtest(test_ekf_gyro_noise unit calibration/test_ekf_gyro_noise.cpp)
target_link_libraries(test_ekf_gyro_noise PRIVATE imuwb_calibration)

imuwb_gtest(test_clock_and_mounting unit calibration/test_clock_and_mounting.cpp)
target_link_libraries(test_clock_and_mounting PRIVATE imuwb_calibration imuwb_simulation)
imuwb_gtest(test_profile_comparison unit calibration/test_profile_comparison.cpp)
target_link_libraries(test_profile_comparison PRIVATE imuwb_calibration)

imuwb_gtest(test_decoders unit protocol/test_decoders.cpp)
target_link_libraries(test_decoders PRIVATE imuwb_protocol imuwb_simulation)
imuwb_gtest(test_reference_devices unit protocol/test_reference_devices.cpp)
target_link_libraries(test_reference_devices PRIVATE imuwb_protocol)
target_include_directories(test_reference_devices PRIVATE ${PROJECT_SOURCE_DIR}/app/protocol/src)
imuwb_gtest(test_ximu3 unit protocol/test_ximu3.cpp)
target_link_libraries(test_ximu3 PRIVATE imuwb_protocol)
imuwb_gtest(test_mavlink_streams unit protocol/test_mavlink_streams.cpp)
target_link_libraries(test_mavlink_streams PRIVATE imuwb_device)
imuwb_gtest(test_sample_clock unit protocol/test_sample_clock.cpp)
target_link_libraries(test_sample_clock PRIVATE imuwb_device)
imuwb_gtest(test_link_statistics unit app/test_link_statistics.cpp)
target_link_libraries(test_link_statistics PRIVATE imuwb_device)

imuwb_gtest(test_ulog unit flightlog/test_ulog.cpp)
target_link_libraries(test_ulog PRIVATE imuwb_flightlog)
imuwb_gtest(test_dataflash unit flightlog/test_dataflash.cpp)
target_link_libraries(test_dataflash PRIVATE imuwb_flightlog imuwb_simulation)

imuwb_gtest(test_magnetometer_timing integration estimator/test_magnetometer_timing.cpp)
target_link_libraries(test_magnetometer_timing PRIVATE imuwb_estimator imuwb_simulation)
imuwb_gtest(test_gyro_scale integration estimator/test_gyro_scale.cpp)
target_link_libraries(test_gyro_scale PRIVATE imuwb_estimator imuwb_simulation)

imuwb_gtest(test_reference_alignment unit estimator/test_reference_alignment.cpp)
target_link_libraries(test_reference_alignment PRIVATE imuwb_estimator imuwb_simulation)

imuwb_gtest(test_paper_claims integration estimator/test_paper_claims.cpp)
target_link_libraries(test_paper_claims PRIVATE imuwb_estimator imuwb_simulation)

if(IMUWB_BUILD_APP)
  find_package(Qt6 6.4 REQUIRED COMPONENTS Test Gui Network)
  function(imuwb_qtest name label)
    add_executable(${name} ${ARGN})
    target_link_libraries(${name} PRIVATE Qt6::Test imuwb_io imuwb_warnings)
    target_compile_definitions(${name} PRIVATE IMUWB_SHARED_DIR="${IMUWB_SHARED_DIR}"
                               IMUWB_CLI="$<TARGET_FILE:imuwb_cli>")
    set_target_properties(${name} PROPERTIES AUTOMOC ON)
    add_test(NAME ${name} COMMAND ${name})
    set_tests_properties(${name} PROPERTIES LABELS ${label})
  endfunction()
  imuwb_qtest(test_session_csv unit app/test_session_csv.cpp)
  imuwb_qtest(test_session_manifest unit app/test_session_manifest.cpp)
  imuwb_qtest(test_calibration_profile unit app/test_calibration_profile.cpp)
  imuwb_qtest(test_calibration_exports unit app/test_calibration_exports.cpp)
  target_compile_definitions(test_calibration_exports PRIVATE IMUWB_C_COMPILER="${CMAKE_C_COMPILER}")
  imuwb_qtest(test_broad_dataset integration app/test_broad_dataset.cpp)
  imuwb_qtest(test_flight_logs integration app/test_flight_logs.cpp)
  imuwb_qtest(test_cli integration app/test_cli.cpp)
  add_dependencies(test_cli imuwb_cli)
  target_include_directories(test_cli PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support)
  imuwb_qtest(test_cli_outputs integration app/test_cli_outputs.cpp)
  add_dependencies(test_cli_outputs imuwb_cli)
  target_include_directories(test_cli_outputs PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support)
  target_compile_definitions(test_cli_outputs PRIVATE IMUWB_README="${PROJECT_SOURCE_DIR}/README.md")
  imuwb_qtest(test_attitude_view gui views/test_attitude_view.cpp)
  target_link_libraries(test_attitude_view PRIVATE imuwb_views)
  target_compile_definitions(test_attitude_view PRIVATE
                             IMUWB_SCREENSHOT_DIR="${PROJECT_BINARY_DIR}/screenshots")
  imuwb_qtest(test_main_window gui views/test_main_window.cpp)
  target_compile_definitions(test_main_window PRIVATE IMUWB_GUI="$<TARGET_FILE:imuwb_gui>"
                             IMUWB_SCREENSHOT_DIR="${PROJECT_BINARY_DIR}/screenshots")
  add_dependencies(test_main_window imuwb_gui imuwb_cli)
  target_link_libraries(test_main_window PRIVATE Qt6::Gui)
  imuwb_gtest(test_wizard_steps unit wizard/test_wizard_steps.cpp)
  target_link_libraries(test_wizard_steps PRIVATE imuwb_wizard imuwb_io imuwb_simulation)
  target_include_directories(test_wizard_steps PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support)
  imuwb_qtest(test_replay_session integration app/test_replay_session.cpp)
  target_link_libraries(test_replay_session PRIVATE imuwb_device)
  imuwb_qtest(test_calibration_wizard gui views/test_calibration_wizard.cpp)
  target_link_libraries(test_calibration_wizard PRIVATE imuwb_views imuwb_simulation)
  target_compile_definitions(test_calibration_wizard PRIVATE
                             IMUWB_SCREENSHOT_DIR="${PROJECT_BINARY_DIR}/screenshots")
  add_dependencies(test_calibration_wizard imuwb_cli)
  imuwb_qtest(test_bench_panel gui views/test_bench_panel.cpp)
  target_link_libraries(test_bench_panel PRIVATE imuwb_views imuwb_registry)
  target_compile_definitions(test_bench_panel PRIVATE
                             IMUWB_SCREENSHOT_DIR="${PROJECT_BINARY_DIR}/screenshots")
  add_dependencies(test_bench_panel imuwb_cli)
  imuwb_qtest(test_boards_window gui views/test_boards_window.cpp)
  target_link_libraries(test_boards_window PRIVATE imuwb_views imuwb_registry)
  target_include_directories(test_boards_window PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support)
  target_compile_definitions(test_boards_window PRIVATE
                             IMUWB_SCREENSHOT_DIR="${PROJECT_BINARY_DIR}/screenshots")
  imuwb_qtest(test_replay_window gui views/test_replay_window.cpp)
  target_link_libraries(test_replay_window PRIVATE imuwb_views)
  target_compile_definitions(test_replay_window PRIVATE
                             IMUWB_SCREENSHOT_DIR="${PROJECT_BINARY_DIR}/screenshots")
  add_dependencies(test_replay_window imuwb_cli)
  imuwb_qtest(test_demo_board integration app/test_demo_board.cpp)
  target_link_libraries(test_demo_board PRIVATE imuwb_device)
  add_dependencies(test_demo_board imuwb_cli)
  add_executable(registry_writer app/registry_writer.cpp)
  target_link_libraries(registry_writer PRIVATE imuwb_registry imuwb_warnings)
  imuwb_qtest(test_board_registry integration app/test_board_registry.cpp)
  target_link_libraries(test_board_registry PRIVATE imuwb_registry Qt6::Network)
  target_include_directories(test_board_registry PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support)
  target_compile_definitions(test_board_registry PRIVATE
                             IMUWB_REGISTRY_WRITER="$<TARGET_FILE:registry_writer>")
  imuwb_qtest(test_reference_device integration app/test_reference_device.cpp)
  target_link_libraries(test_reference_device PRIVATE imuwb_device)
  add_dependencies(test_reference_device imuwb_cli)
  imuwb_qtest(test_device_link integration app/test_device_link.cpp)
  target_link_libraries(test_device_link PRIVATE imuwb_device)
  add_dependencies(test_device_link imuwb_cli)
endif()
