# SPDX-License-Identifier: GPL-3.0-or-later
cmake_minimum_required(VERSION 3.25)
# Language C is required: VTK's CMake package links MPI::MPI_C.
project(imu_workbench VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

option(IMUWB_BUILD_APP "Build the Qt application and CLI (needs Qt 6)" ON)
option(IMUWB_BUILD_TESTS "Build the tests" ON)
option(IMUWB_BUILD_BENCH "Build the benchmarks under bench/" ON)

# Where the read-only datasets live (beside the project root, see README).
set(IMUWB_SHARED_DIR "${PROJECT_SOURCE_DIR}/../shared" CACHE PATH "Shared datasets folder")

# Warnings apply to project targets only; third-party headers are included as SYSTEM.
add_library(imuwb_warnings INTERFACE)
# GCC 12 reports -Wmaybe-uninitialized / -Wdangling-pointer false positives inside Eigen's
# inlined SSE code (GCC bug 105593 and relatives); they are not about project code.
target_compile_options(imuwb_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow=local
  -Wno-maybe-uninitialized -Wno-dangling-pointer)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)

if(IMUWB_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
endif()

add_subdirectory(estimator)
add_subdirectory(simulation)

if(IMUWB_BUILD_APP)
  add_subdirectory(app)
endif()

if(IMUWB_BUILD_TESTS)
  add_subdirectory(tests)
endif()

if(IMUWB_BUILD_BENCH)
  add_subdirectory(bench)
endif()
