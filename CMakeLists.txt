# SPDX-License-Identifier: GPL-3.0-or-later
cmake_minimum_required(VERSION 3.25)
# Language C is required: VTK's CMake package links MPI::MPI_C.
project(imu_workbench VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
# Link-time optimisation lets the EKF's small model functions inline into the filter step.
if(CMAKE_BUILD_TYPE STREQUAL "Release")
  set(CMAKE_INTERPROCEDURAL_OPTIMIZATION ON)
endif()

option(IMUWB_BUILD_APP "Build the Qt application and CLI (needs Qt 6)" ON)
option(IMUWB_BUILD_TESTS "Build the tests" ON)
option(IMUWB_BUILD_BENCH "Build the benchmarks under bench/" ON)
# The fuzz build (preset `fuzz`, clang): the decoders and their libFuzzer targets only.
option(IMUWB_FUZZ "Build only the protocol decoders and their libFuzzer targets (clang)" OFF)

# The EKF's 8 x 8 covariance kernels run about twice as fast with AVX2 + FMA. The project is
# built on the machine that runs it (./workbench setup), so use them when this CPU has them.
# The flag applies to every target: Eigen's alignment must agree across the whole program.
option(IMUWB_USE_HOST_SIMD "Build for x86-64-v3 (AVX2, FMA) when the build machine supports it" ON)
if(IMUWB_USE_HOST_SIMD AND CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  include(CheckCXXSourceRuns)
  set(CMAKE_REQUIRED_FLAGS "-march=x86-64-v3")
  check_cxx_source_runs("int main() { return (__builtin_cpu_supports(\"avx2\") && __builtin_cpu_supports(\"fma\")) ? 0 : 1; }"
                        IMUWB_HOST_HAS_X86_64_V3)
  unset(CMAKE_REQUIRED_FLAGS)
  if(IMUWB_HOST_HAS_X86_64_V3)
    add_compile_options(-march=x86-64-v3)
  endif()
endif()

# Where the read-only datasets live (beside the project root, see README).
set(IMUWB_SHARED_DIR "${PROJECT_SOURCE_DIR}/../shared" CACHE PATH "Shared datasets folder")

# Warnings apply to project targets only; third-party headers are included as SYSTEM.
add_library(imuwb_warnings INTERFACE)
target_compile_options(imuwb_warnings INTERFACE -Wall -Wextra -Wpedantic
  $<$<CXX_COMPILER_ID:GNU>:-Wshadow=local> $<$<CXX_COMPILER_ID:Clang>:-Wshadow-uncaptured-local>)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)

if(IMUWB_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
endif()

add_subdirectory(estimator)
if(IMUWB_FUZZ)
  enable_testing()
  add_subdirectory(app/protocol)
  add_subdirectory(app/flightlog)
  add_subdirectory(fuzz)
  return()
endif()
add_subdirectory(calibration)
add_subdirectory(simulation)
add_subdirectory(app/protocol)
add_subdirectory(app/flightlog)

if(IMUWB_BUILD_APP)
  add_subdirectory(views)
  add_subdirectory(app)
endif()

if(IMUWB_BUILD_TESTS)
  add_subdirectory(tests)
endif()

if(IMUWB_BUILD_BENCH)
  add_subdirectory(bench)
endif()
