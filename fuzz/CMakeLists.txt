# SPDX-License-Identifier: GPL-3.0-or-later
# libFuzzer targets for every decoder, MotionCal's calibration packet and the ULog and DataFlash
# readers (clang only: the `fuzz` preset). ctest label `fuzz`: each target runs for IMUWB_FUZZ_SECONDS from a
# seed corpus made by the encoders.
set(IMUWB_FUZZ_SECONDS 15 CACHE STRING "seconds each fuzz target runs under ctest")
add_executable(make_seed_corpus make_seed_corpus.cpp)
target_link_libraries(make_seed_corpus PRIVATE imuwb_protocol imuwb_flightlog imuwb_warnings)
target_include_directories(make_seed_corpus PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
add_test(NAME fuzz_seed_corpus COMMAND make_seed_corpus ${CMAKE_CURRENT_BINARY_DIR}/corpus
                                        ${IMUWB_SHARED_DIR}/datasets/px4-ulog)
set_tests_properties(fuzz_seed_corpus PROPERTIES LABELS fuzz FIXTURES_SETUP fuzz_corpus)

# One libFuzzer target NAME from SOURCE linked to LIBRARY, run under ctest from corpus/CORPUS for
# IMUWB_FUZZ_SECONDS with inputs up to MAX_LEN bytes.
function(imuwb_fuzz_target name source library corpus max_len)
  add_executable(${name} ${source})
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_libraries(${name} PRIVATE ${library} imuwb_warnings)
  file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/work_${corpus})
  add_test(NAME ${name}
           COMMAND ${name} -max_total_time=${IMUWB_FUZZ_SECONDS} -max_len=${max_len} -timeout=10
                   -rss_limit_mb=2048 -print_final_stats=1
                   ${CMAKE_CURRENT_BINARY_DIR}/work_${corpus} ${CMAKE_CURRENT_BINARY_DIR}/corpus/${corpus})
  set_tests_properties(${name} PROPERTIES LABELS fuzz FIXTURES_REQUIRED fuzz_corpus TIMEOUT 300)
endfunction()

foreach(format native ascii motioncal mavlink vectornav xsens ximu3)
  imuwb_fuzz_target(fuzz_${format} fuzz_decoder.cpp imuwb_protocol ${format} 4096)
  target_compile_definitions(fuzz_${format} PRIVATE IMUWB_FUZZ_FORMAT="${format}")
endforeach()

# The ULog reader takes untrusted files (issue 14, point 9): any bytes must give a log or a
# UlogError, and a log must give a session or a UlogError, never a crash or a sanitizer report.
imuwb_fuzz_target(fuzz_ulog fuzz_ulog.cpp imuwb_flightlog ulog 65536)
# ArduPilot's DataFlash logs likewise: any bytes give a log or a DataflashError, a log a session
# or a DataflashError.
imuwb_fuzz_target(fuzz_dataflash fuzz_dataflash.cpp imuwb_flightlog dataflash 16384)

# MotionCal's calibration packet and echo (issue 14, point 9), with the other wire formats.
imuwb_fuzz_target(fuzz_motioncal_packet fuzz_motioncal_packet.cpp imuwb_protocol motioncal_packet 512)
