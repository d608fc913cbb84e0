# SPDX-License-Identifier: GPL-3.0-or-later
# libFuzzer targets for every decoder, MotionCal's calibration packet and the ULog reader (clang only: the `fuzz` preset). ctest label `fuzz`: each
# target runs for IMUWB_FUZZ_SECONDS from a seed corpus made by the encoders.
set(IMUWB_FUZZ_SECONDS 15 CACHE STRING "seconds each fuzz target runs under ctest")
add_executable(make_seed_corpus make_seed_corpus.cpp)
target_link_libraries(make_seed_corpus PRIVATE imuwb_protocol imuwb_warnings)
add_test(NAME fuzz_seed_corpus COMMAND make_seed_corpus ${CMAKE_CURRENT_BINARY_DIR}/corpus
                                        ${IMUWB_SHARED_DIR}/datasets/px4-ulog)
set_tests_properties(fuzz_seed_corpus PROPERTIES LABELS fuzz FIXTURES_SETUP fuzz_corpus)
foreach(format native ascii motioncal mavlink)
  add_executable(fuzz_${format} fuzz_decoder.cpp)
  target_compile_definitions(fuzz_${format} PRIVATE IMUWB_FUZZ_FORMAT="${format}")
  target_compile_options(fuzz_${format} PRIVATE -fsanitize=fuzzer)
  target_link_options(fuzz_${format} PRIVATE -fsanitize=fuzzer)
  target_link_libraries(fuzz_${format} PRIVATE imuwb_protocol imuwb_warnings)
  file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/work_${format})
  add_test(NAME fuzz_${format}
           COMMAND fuzz_${format} -max_total_time=${IMUWB_FUZZ_SECONDS} -max_len=4096
                   -timeout=10 -rss_limit_mb=2048 -print_final_stats=1
                   ${CMAKE_CURRENT_BINARY_DIR}/work_${format} ${CMAKE_CURRENT_BINARY_DIR}/corpus/${format})
  set_tests_properties(fuzz_${format} PROPERTIES LABELS fuzz FIXTURES_REQUIRED fuzz_corpus
                       TIMEOUT 300)
endforeach()

# The ULog reader takes untrusted files (issue 14, point 9): any bytes must give a log or a
# UlogError, and a log must give a session or a UlogError, never a crash or a sanitizer report.
add_executable(fuzz_ulog fuzz_ulog.cpp)
target_compile_options(fuzz_ulog PRIVATE -fsanitize=fuzzer)
target_link_options(fuzz_ulog PRIVATE -fsanitize=fuzzer)
target_link_libraries(fuzz_ulog PRIVATE imuwb_flightlog imuwb_warnings)
file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/work_ulog)
add_test(NAME fuzz_ulog
         COMMAND fuzz_ulog -max_total_time=${IMUWB_FUZZ_SECONDS} -max_len=65536 -timeout=10
                 -rss_limit_mb=2048 -print_final_stats=1 ${CMAKE_CURRENT_BINARY_DIR}/work_ulog
                 ${CMAKE_CURRENT_BINARY_DIR}/corpus/ulog)
set_tests_properties(fuzz_ulog PROPERTIES LABELS fuzz FIXTURES_REQUIRED fuzz_corpus TIMEOUT 300)

# MotionCal's calibration packet and echo (issue 14, point 9), with the other wire formats.
add_executable(fuzz_motioncal_packet fuzz_motioncal_packet.cpp)
target_compile_options(fuzz_motioncal_packet PRIVATE -fsanitize=fuzzer)
target_link_options(fuzz_motioncal_packet PRIVATE -fsanitize=fuzzer)
target_link_libraries(fuzz_motioncal_packet PRIVATE imuwb_protocol imuwb_warnings)
file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/work_motioncal_packet)
add_test(NAME fuzz_motioncal_packet
         COMMAND fuzz_motioncal_packet -max_total_time=${IMUWB_FUZZ_SECONDS} -max_len=512
                 -timeout=10 -rss_limit_mb=2048 -print_final_stats=1
                 ${CMAKE_CURRENT_BINARY_DIR}/work_motioncal_packet
                 ${CMAKE_CURRENT_BINARY_DIR}/corpus/motioncal_packet)
set_tests_properties(fuzz_motioncal_packet PROPERTIES LABELS fuzz FIXTURES_REQUIRED fuzz_corpus
                     TIMEOUT 300)
