# SPDX-License-Identifier: Apache-2.0
# Build options shared by every part of ptmkit.
# Tests and benchmarks default to ON only when ptmkit is the top-level project: a project that
# pulls ptmkit in with add_subdirectory/FetchContent gets the libraries, not our test suites.
option(PTMKIT_BUILD_TESTS "Build the GoogleTest suites" ${PROJECT_IS_TOP_LEVEL})
option(PTMKIT_BUILD_BENCH "Build the benchmarks in bench/" ${PROJECT_IS_TOP_LEVEL})
option(PTMKIT_CORE_ONLY "Only the core library, without glue, tests, benchmarks or install rules \
(how opencv_module/ptm builds the core inside an OpenCV source tree)" OFF)
option(PTMKIT_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
set(PTMKIT_MARCH "" CACHE STRING
    "Value for -march for all code. Empty (the default): the compiler's baseline, a binary that runs on any \
CPU of the architecture, its hot kernels compiled per SIMD level and chosen at run time (cmake/PtmkitSimd.cmake). \
'native' tunes everything for the build machine (the binary may then not run elsewhere).")

# Real test data lives outside the repository. Tests look for it when they run, not when CMake
# configures (data that appears later is then used without reconfiguring): the environment
# variable PTMKIT_TEST_DATA, else this cache value, else ../shared/data beside the source tree.
# PTMKIT_TEST_DATA_DIR is the compiled-in fallback; PTMKIT_TEST_ENV is the CTest ENVIRONMENT
# entry that passes it to tests (it sets PTMKIT_TEST_DATA only when the cache value is given, so
# an environment variable set at test time is not overridden by an empty one).
set(PTMKIT_TEST_DATA "" CACHE PATH
    "Folder of the shared real test data; empty: $PTMKIT_TEST_DATA at test time, else ../shared/data")
if(PTMKIT_TEST_DATA)
  set(PTMKIT_TEST_DATA_DIR "${PTMKIT_TEST_DATA}")
  set(PTMKIT_TEST_ENV "PTMKIT_TEST_DATA=${PTMKIT_TEST_DATA}")
else()
  get_filename_component(PTMKIT_TEST_DATA_DIR "${PROJECT_SOURCE_DIR}/../shared/data" ABSOLUTE)
  set(PTMKIT_TEST_ENV "PTMKIT_TEST_DATA_FALLBACK=${PTMKIT_TEST_DATA_DIR}")
endif()

add_library(ptmkit_warnings INTERFACE)
target_compile_options(ptmkit_warnings INTERFACE -Wall -Wextra)

add_library(ptmkit_arch INTERFACE)
if(PTMKIT_MARCH)
  include(CheckCXXCompilerFlag)
  check_cxx_compiler_flag("-march=${PTMKIT_MARCH}" PTMKIT_HAVE_MARCH)
  if(PTMKIT_HAVE_MARCH)
    target_compile_options(ptmkit_arch INTERFACE -march=${PTMKIT_MARCH})
  endif()
endif()

if(PTMKIT_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

include(PtmkitSimd)  # the SIMD levels kernel sources are compiled for
