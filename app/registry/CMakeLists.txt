# SPDX-License-Identifier: GPL-3.0-or-later
# The board registry (Qt SQL: SQLite by default, PostgreSQL for several benches). No widgets.
find_package(Qt6 6.4 REQUIRED COMPONENTS Core Sql)
add_library(imuwb_registry STATIC src/board_registry.cpp)
target_include_directories(imuwb_registry PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(imuwb_registry PUBLIC imuwb_io imuwb_calibration Qt6::Core Qt6::Sql
  PRIVATE imuwb_warnings)
