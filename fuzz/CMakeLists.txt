# libFuzzer targets: fuzz_read_ptm (the .ptm reader), fuzz_web (the web RTI parsers), plus fuzz_make_seeds (seed corpus).
# Needs clang with -fsanitize=fuzzer; with any other compiler (the default GCC build) this
# folder switches itself off. fuzz/run configures it standalone (cmake -S fuzz) with clang,
# building only the reader's sources with ASan+UBSan+coverage, which keeps the build quick.
cmake_minimum_required(VERSION 3.20)
if(CMAKE_SOURCE_DIR STREQUAL CMAKE_CURRENT_SOURCE_DIR)
  project(ptmkit_fuzz LANGUAGES C CXX)
  set(CMAKE_CXX_STANDARD 20)
  set(CMAKE_CXX_STANDARD_REQUIRED ON)
  find_package(JPEG REQUIRED)
  find_package(Threads REQUIRED)
endif()

if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(STATUS "ptmkit: fuzz/ skipped (needs clang, compiler is ${CMAKE_CXX_COMPILER_ID})")
  return()
endif()
include(CheckCXXSourceCompiles)
set(CMAKE_REQUIRED_FLAGS -fsanitize=fuzzer)
set(CMAKE_REQUIRED_LINK_OPTIONS -fsanitize=fuzzer)
check_cxx_source_compiles("
  #include <cstddef>
  #include <cstdint>
  extern \"C\" int LLVMFuzzerTestOneInput(const std::uint8_t*, std::size_t) { return 0; }"
  PTMKIT_HAVE_LIBFUZZER)
unset(CMAKE_REQUIRED_FLAGS)
unset(CMAKE_REQUIRED_LINK_OPTIONS)
if(NOT PTMKIT_HAVE_LIBFUZZER)
  message(STATUS "ptmkit: fuzz/ skipped (clang without the libFuzzer runtime)")
  return()
endif()

set(_core ${CMAKE_CURRENT_SOURCE_DIR}/../core)
file(GLOB _reader_sources CONFIGURE_DEPENDS ${_core}/src/format/*.cpp)
# The web RTI parsers (fuzz_web) beside the .ptm reader.
file(GLOB _web_sources CONFIGURE_DEPENDS ${_core}/src/web/*.cpp)
list(APPEND _reader_sources ${_web_sources} ${_core}/src/model/error.cpp ${_core}/src/model/model.cpp
     ${_core}/src/parallel/parallel.cpp ${_core}/src/simd/simd.cpp)
# The writers' kernels (format/*_kernels.cpp) at the scalar level only: the core builds one copy per
# SIMD level (cmake/PtmkitSimd.cmake); the fuzzer needs one, and no level flags.
file(GLOB _kernel_sources CONFIGURE_DEPENDS ${_core}/src/format/*_kernels.cpp)
set_source_files_properties(${_kernel_sources} PROPERTIES COMPILE_DEFINITIONS PTMKIT_SIMD_NS=scalar
                            COMPILE_OPTIONS -Wno-psabi)  # 8-lane vectors passed without AVX: one copy, no ABI boundary
set(_sanitize -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)

add_library(ptmkit_fuzz_reader OBJECT ${_reader_sources})
target_include_directories(ptmkit_fuzz_reader PUBLIC ${_core}/include ${_core}/src)
target_compile_options(ptmkit_fuzz_reader PUBLIC ${_sanitize} -g PRIVATE -fsanitize=fuzzer-no-link)
target_link_libraries(ptmkit_fuzz_reader PUBLIC JPEG::JPEG Threads::Threads)
target_link_options(ptmkit_fuzz_reader PUBLIC ${_sanitize})

add_executable(fuzz_read_ptm fuzz_read_ptm.cpp)
target_link_libraries(fuzz_read_ptm PRIVATE ptmkit_fuzz_reader)
target_compile_options(fuzz_read_ptm PRIVATE -fsanitize=fuzzer)
target_link_options(fuzz_read_ptm PRIVATE -fsanitize=fuzzer)

# The web format's info.json / .dzi / .tzi parsers; seeds in seeds/fuzz_web/ (first byte: the parser).
add_executable(fuzz_web fuzz_web.cpp)
target_link_libraries(fuzz_web PRIVATE ptmkit_fuzz_reader)
target_compile_options(fuzz_web PRIVATE -fsanitize=fuzzer)
target_link_options(fuzz_web PRIVATE -fsanitize=fuzzer)

# The seeds are the format tests' sample files, built on the test-support library's PTMs.
add_executable(fuzz_make_seeds make_seeds.cpp ${CMAKE_CURRENT_SOURCE_DIR}/../tests/support/src/synthetic.cpp)
target_link_libraries(fuzz_make_seeds PRIVATE ptmkit_fuzz_reader)
target_include_directories(fuzz_make_seeds PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../tests/format
                           ${CMAKE_CURRENT_SOURCE_DIR}/../tests/support/include)

# relight's .dome files: the strict JSON reader and the dome's fields (fuzz_dome).
add_executable(fuzz_dome fuzz_dome.cpp ${_core}/src/fit/dome.cpp ${_core}/src/util/json.cpp)
target_link_libraries(fuzz_dome PRIVATE ptmkit_fuzz_reader)
target_compile_options(fuzz_dome PRIVATE -fsanitize=fuzzer)
target_link_options(fuzz_dome PRIVATE -fsanitize=fuzzer)
