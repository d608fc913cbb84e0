# SPDX-License-Identifier: GPL-3.0-or-later
# Benchmarks are executables, never tests; results and commands in docs/.
find_package(benchmark REQUIRED)
add_executable(bench_filters bench_filters.cpp)
target_link_libraries(bench_filters PRIVATE imuwb_estimator imuwb_simulation benchmark::benchmark imuwb_warnings)

add_executable(bench_calibration bench_calibration.cpp)
target_link_libraries(bench_calibration PRIVATE imuwb_calibration imuwb_simulation benchmark::benchmark imuwb_warnings)

if(IMUWB_BUILD_APP)
  add_executable(calibration_sigma_coverage calibration_sigma_coverage.cpp)
  target_link_libraries(calibration_sigma_coverage PRIVATE imuwb_io imuwb_calibration imuwb_simulation imuwb_warnings)
  add_executable(calibration_accuracy calibration_accuracy.cpp)
  target_link_libraries(calibration_accuracy PRIVATE imuwb_io imuwb_calibration imuwb_simulation imuwb_warnings)
  add_executable(robust_cross_validation robust_cross_validation.cpp development_data.cpp)
  target_link_libraries(robust_cross_validation PRIVATE imuwb_io imuwb_simulation imuwb_warnings)
  target_compile_definitions(robust_cross_validation PRIVATE IMUWB_SHARED_DIR="${IMUWB_SHARED_DIR}")
  add_executable(wizard_accuracy wizard_accuracy.cpp)
  target_link_libraries(wizard_accuracy PRIVATE imuwb_wizard imuwb_io imuwb_simulation imuwb_warnings)
  target_include_directories(wizard_accuracy PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
endif()

add_executable(magnetometer_sigma_coverage magnetometer_sigma_coverage.cpp)
target_link_libraries(magnetometer_sigma_coverage PRIVATE imuwb_calibration imuwb_simulation imuwb_warnings)
target_include_directories(magnetometer_sigma_coverage PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)

add_executable(beta_interval_coverage beta_interval_coverage.cpp)
target_link_libraries(beta_interval_coverage PRIVATE imuwb_calibration imuwb_simulation imuwb_warnings)

add_executable(bench_flightlog bench_flightlog.cpp)
target_link_libraries(bench_flightlog PRIVATE imuwb_flightlog benchmark::benchmark imuwb_warnings)
target_compile_definitions(bench_flightlog PRIVATE IMUWB_SHARED_DIR="${IMUWB_SHARED_DIR}")

if(IMUWB_BUILD_APP)
  add_executable(record_kill9 record_kill9.cpp)
  target_link_libraries(record_kill9 PRIVATE imuwb_device imuwb_warnings)
  target_compile_definitions(record_kill9 PRIVATE IMUWB_CLI="$<TARGET_FILE:imuwb_cli>")
  add_executable(replay_refilter replay_refilter.cpp)
  target_link_libraries(replay_refilter PRIVATE imuwb_device imuwb_warnings)
  target_compile_definitions(replay_refilter PRIVATE IMUWB_SHARED_DIR="${IMUWB_SHARED_DIR}")
endif()
