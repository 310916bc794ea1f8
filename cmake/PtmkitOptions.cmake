# Build options shared by every part of ptmkit.
option(PTMKIT_BUILD_TESTS "Build the GoogleTest suites" ON)
option(PTMKIT_BUILD_BENCH "Build the benchmarks in bench/" ON)
option(PTMKIT_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
set(PTMKIT_MARCH "" CACHE STRING
    "Value for -march for all code. Empty (the default): the compiler's baseline, a binary that runs on any \
CPU of the architecture, its hot kernels compiled per SIMD level and chosen at run time (cmake/PtmkitSimd.cmake). \
'native' tunes everything for the build machine (the binary may then not run elsewhere).")

# Real test data lives outside the repository; tests find it through this one setting
# (also read from the environment variable of the same name at test time).
set(_ptmkit_default_data "")
if(EXISTS "${PROJECT_SOURCE_DIR}/../shared/data")
  get_filename_component(_ptmkit_default_data "${PROJECT_SOURCE_DIR}/../shared/data" ABSOLUTE)
endif()
if(DEFINED ENV{PTMKIT_TEST_DATA})
  set(_ptmkit_default_data "$ENV{PTMKIT_TEST_DATA}")
endif()
set(PTMKIT_TEST_DATA "${_ptmkit_default_data}" CACHE PATH "Folder of the shared real test data (may be empty)")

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
