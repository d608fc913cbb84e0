# SPDX-License-Identifier: GPL-3.0-or-later
# The wire formats: pure decoders and encoders over bytes (no Qt, no I/O), so that the device
# link, replay, the fuzzers and firmware share them. The native frame's encoder is the
# firmware's own C99 file.
add_library(imuwb_protocol STATIC
  src/decoder.cpp
  src/line_splitter.cpp
  src/native_decoder.cpp
  src/motioncal_decoder.cpp
  src/motioncal_packet.cpp
  src/ascii_decoder.cpp
  src/mavlink.cpp
  src/mavlink_decoder.cpp
  src/vectornav_decoder.cpp
  src/xsens_decoder.cpp
  src/ximu3_decoder.cpp
  src/decoder_registry.cpp
  src/encoder.cpp
  ${PROJECT_SOURCE_DIR}/resources/firmware/imuwb_frame.c
)
target_include_directories(imuwb_protocol
  PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src ${PROJECT_SOURCE_DIR}/resources/firmware)
# SHA-256 for MAVLink 2 signatures (nettle, Debian's nettle-dev).
find_package(PkgConfig REQUIRED)
pkg_check_modules(NETTLE REQUIRED IMPORTED_TARGET nettle)
target_link_libraries(imuwb_protocol PUBLIC imuwb_estimator PRIVATE imuwb_warnings PkgConfig::NETTLE)
