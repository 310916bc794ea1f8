# SPDX-License-Identifier: Apache-2.0
# Benchmarks: each bench/<name>.cpp becomes bench_<name>. Google Benchmark programs compare the
# fast path with its reference in the same run; run them from a Release build.
find_package(benchmark QUIET)
if(NOT benchmark_FOUND)
  message(STATUS "ptmkit: Google Benchmark not found, bench/ skipped")
  return()
endif()
file(GLOB bench_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
foreach(src ${bench_sources})
  get_filename_component(name ${src} NAME_WE)
  add_executable(bench_${name} ${src})
  target_link_libraries(bench_${name} PRIVATE ptmkit::core ptmkit_test_support benchmark::benchmark ptmkit_warnings ptmkit_arch
                        Threads::Threads JPEG::JPEG Eigen3::Eigen)
  target_include_directories(bench_${name} PRIVATE ${PROJECT_SOURCE_DIR}/core/src ${PROJECT_SOURCE_DIR}/bench)
  target_compile_definitions(bench_${name} PRIVATE PTMKIT_TEST_DATA_DEFAULT="${PTMKIT_TEST_DATA_DIR}")
  if(PTMKIT_HAVE_X86_LEVELS)
    target_compile_definitions(bench_${name} PRIVATE PTMKIT_SIMD_X86)  # every level's kernel table, as core sees them
  endif()
endforeach()
