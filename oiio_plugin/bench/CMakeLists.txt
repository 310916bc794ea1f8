# SPDX-License-Identifier: Apache-2.0
# bench_oiio_read: the plugin's read of a PTM vs the core's own read + relight (target ratio <= 1.1).
find_package(benchmark QUIET)
if(NOT benchmark_FOUND)
  message(STATUS "ptmkit: Google Benchmark not found, bench_oiio_read skipped")
  return()
endif()
add_executable(bench_oiio_read oiio_read.cpp)
target_link_libraries(bench_oiio_read PRIVATE ptmkit_oiio_ptm benchmark::benchmark ptmkit_warnings)
target_compile_definitions(bench_oiio_read PRIVATE PTMKIT_TEST_DATA_DEFAULT="${PTMKIT_TEST_DATA_DIR}")
