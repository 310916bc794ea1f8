# SPDX-License-Identifier: Apache-2.0
# libFuzzer targets, one per parser family (PTMKIT_FUZZ_TARGETS below, the one list fuzz/run reads),
# plus fuzz_make_seeds (their seed corpora). Needs clang with -fsanitize=fuzzer; with any other
# compiler (the default GCC build) this folder switches itself off. fuzz/run configures it
# standalone (cmake -S fuzz) with clang, building only the parsers' sources (named object libraries
# of explicit source lists) with ASan+UBSan+coverage, which keeps the build quick.
cmake_minimum_required(VERSION 3.20)
if(CMAKE_SOURCE_DIR STREQUAL CMAKE_CURRENT_SOURCE_DIR)
  project(ptmkit_fuzz LANGUAGES C CXX)
  set(CMAKE_CXX_STANDARD 20)
  set(CMAKE_CXX_STANDARD_REQUIRED ON)
  find_package(JPEG REQUIRED)
  find_package(PNG REQUIRED)
  find_package(TIFF REQUIRED)
  find_package(ZLIB REQUIRED)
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

set(_root ${CMAKE_CURRENT_SOURCE_DIR}/..)
set(_core ${_root}/core/src)
set(_sanitize -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)

# An object library of sources built for fuzzing: sanitizers, coverage, no SIMD level flags.
function(ptmkit_fuzz_objects name)
  add_library(${name} OBJECT ${ARGN})
  target_include_directories(${name} PUBLIC ${_root}/core/include ${_core} ${_root}/photo_io/include)
  target_compile_options(${name} PUBLIC ${_sanitize} -g PRIVATE -fsanitize=fuzzer-no-link)
  target_link_options(${name} PUBLIC ${_sanitize})
endfunction()

# The readers: .ptm (text header, raw and JPEG payloads), .rti, and what they build on.
ptmkit_fuzz_objects(ptmkit_fuzz_format
  ${_core}/format/file_io.cpp ${_core}/format/header.cpp ${_core}/format/jpeg.cpp ${_core}/format/jpeg_codec.cpp
  ${_core}/format/jpeg_model.cpp ${_core}/format/jpeg_write.cpp ${_core}/format/raw.cpp ${_core}/format/read.cpp
  ${_core}/format/text.cpp ${_core}/format/write.cpp ${_core}/format/quantise_kernels.cpp
  ${_core}/rti/rti.cpp ${_core}/rti/rti_normals.cpp ${_core}/rti/rti_write.cpp
  ${_core}/model/coeff_image.cpp ${_core}/model/error.cpp ${_core}/model/image.cpp ${_core}/model/model.cpp
  ${_core}/parallel/parallel.cpp ${_core}/simd/simd.cpp ${_core}/lights/lp.cpp ${_core}/util/json.cpp)
target_link_libraries(ptmkit_fuzz_format PUBLIC JPEG::JPEG Threads::Threads)
# What follows a parse: relighting in every mode, normals (for PTMs and .rti files).
ptmkit_fuzz_objects(ptmkit_fuzz_relight
  ${_core}/relight/enhance.cpp ${_core}/relight/normals.cpp ${_core}/relight/relight.cpp
  ${_core}/relight/rows_kernels.cpp ${_core}/rti/rti_relight.cpp ${_core}/reflectance/reflectance.cpp)
# The web RTI folders (info.json, .dzi, .tzi/.tzb, the planes): the reflectance reader opens them,
# so every target that relights links them too.
ptmkit_fuzz_objects(ptmkit_fuzz_web
  ${_core}/web/web_jpeg.cpp ${_core}/web/web_layout.cpp ${_core}/web/web_publish.cpp
  ${_core}/web/web_read.cpp ${_core}/web/web_relight.cpp)
target_link_libraries(ptmkit_fuzz_web PUBLIC JPEG::JPEG)
# The photo codecs of photo_io.
ptmkit_fuzz_objects(ptmkit_fuzz_photo_io
  ${_root}/photo_io/src/exif.cpp ${_root}/photo_io/src/folder.cpp ${_root}/photo_io/src/jpeg.cpp
  ${_root}/photo_io/src/pfm.cpp ${_root}/photo_io/src/png.cpp ${_root}/photo_io/src/pnm.cpp
  ${_root}/photo_io/src/reader.cpp ${_root}/photo_io/src/tiff.cpp)
target_compile_definitions(ptmkit_fuzz_photo_io PRIVATE PTMKIT_HAVE_TIFF=1)
target_include_directories(ptmkit_fuzz_photo_io PRIVATE ${_root}/photo_io/src)
target_link_libraries(ptmkit_fuzz_photo_io PUBLIC JPEG::JPEG PNG::PNG TIFF::TIFF ZLIB::ZLIB)

# The kernels (*_kernels.cpp) at the scalar level only: the core builds one copy per SIMD level
# (cmake/PtmkitSimd.cmake); the fuzzer needs one, and no level flags.
set_source_files_properties(${_core}/format/quantise_kernels.cpp ${_core}/relight/rows_kernels.cpp PROPERTIES
                            COMPILE_DEFINITIONS PTMKIT_SIMD_NS=scalar
                            COMPILE_OPTIONS -Wno-psabi)  # 8-lane vectors passed without AVX: one copy, no ABI boundary
set_source_files_properties(${_core}/relight/enhance.cpp ${_core}/relight/normals.cpp ${_core}/relight/relight.cpp
                            ${_core}/rti/rti_relight.cpp ${_core}/reflectance/reflectance.cpp PROPERTIES COMPILE_OPTIONS
                            -ffp-contract=off)

# Every fuzz target: ptmkit_fuzz_target(NAME SOURCE [OBJECT_LIBRARY...] [DEFINE name=value]).
# fuzz/run runs each one listed in build/fuzz/targets.txt, with seeds from fuzz_make_seeds
# (build/fuzz/seeds/NAME) and the committed reproducers (fuzz/corpus/NAME).
set(PTMKIT_FUZZ_TARGETS "")
function(ptmkit_fuzz_target name source)
  cmake_parse_arguments(F "" "" "DEFINE" ${ARGN})
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE ${F_UNPARSED_ARGUMENTS})
  target_compile_definitions(${name} PRIVATE ${F_DEFINE})
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  set(PTMKIT_FUZZ_TARGETS ${PTMKIT_FUZZ_TARGETS} ${name} PARENT_SCOPE)
endfunction()

ptmkit_fuzz_target(fuzz_read_ptm fuzz_read_ptm.cpp ptmkit_fuzz_format ptmkit_fuzz_relight ptmkit_fuzz_web)
ptmkit_fuzz_target(fuzz_read_rti fuzz_read_rti.cpp ptmkit_fuzz_format ptmkit_fuzz_relight ptmkit_fuzz_web)
ptmkit_fuzz_target(fuzz_parse_lp fuzz_parse_lp.cpp ptmkit_fuzz_format)
ptmkit_fuzz_target(fuzz_photo_png fuzz_photo.cpp ptmkit_fuzz_photo_io ptmkit_fuzz_format DEFINE PTMKIT_FUZZ_PHOTO_EXT=".png")
ptmkit_fuzz_target(fuzz_photo_jpeg fuzz_photo.cpp ptmkit_fuzz_photo_io ptmkit_fuzz_format DEFINE PTMKIT_FUZZ_PHOTO_EXT=".jpg")
ptmkit_fuzz_target(fuzz_photo_tiff fuzz_photo.cpp ptmkit_fuzz_photo_io ptmkit_fuzz_format DEFINE PTMKIT_FUZZ_PHOTO_EXT=".tif")
ptmkit_fuzz_target(fuzz_photo_pnm fuzz_photo.cpp ptmkit_fuzz_photo_io ptmkit_fuzz_format DEFINE PTMKIT_FUZZ_PHOTO_EXT=".ppm")
ptmkit_fuzz_target(fuzz_photo_pfm fuzz_photo.cpp ptmkit_fuzz_photo_io ptmkit_fuzz_format DEFINE PTMKIT_FUZZ_PHOTO_EXT=".pfm")

# The OIIO plugin's reader through an IOProxy: its sources built for fuzzing, OpenImageIO itself as
# the system library (uninstrumented). Without OpenImageIO the target is left out.
find_package(OpenImageIO CONFIG QUIET)
if(OpenImageIO_FOUND)
  set(_plugin ${_root}/oiio_plugin/ptm.imageio)
  ptmkit_fuzz_objects(ptmkit_fuzz_oiio_plugin ${_plugin}/ptminput.cpp ${_plugin}/ptmoutput.cpp ${_plugin}/ptm_options.cpp)
  target_include_directories(ptmkit_fuzz_oiio_plugin PUBLIC ${_plugin})
  target_link_libraries(ptmkit_fuzz_oiio_plugin PUBLIC OpenImageIO::OpenImageIO)
  ptmkit_fuzz_target(fuzz_oiio_plugin fuzz_oiio_plugin.cpp ptmkit_fuzz_oiio_plugin ptmkit_fuzz_format ptmkit_fuzz_relight ptmkit_fuzz_web)
  # Coefficient images (EXR, TIFF) through the tool's OpenImageIO bridge, which seeds them too.
  ptmkit_fuzz_objects(ptmkit_fuzz_oiio_bridge ${_root}/tools/ptmkit/oiio_bridge/bridge.cpp)
  target_include_directories(ptmkit_fuzz_oiio_bridge PUBLIC ${_root}/tools/ptmkit/oiio_bridge)
  target_link_libraries(ptmkit_fuzz_oiio_bridge PUBLIC OpenImageIO::OpenImageIO)
  ptmkit_fuzz_target(fuzz_coeff_image fuzz_coeff_image.cpp ptmkit_fuzz_oiio_bridge ptmkit_fuzz_format ptmkit_fuzz_relight ptmkit_fuzz_web)
else()
  message(STATUS "ptmkit: OpenImageIO not found: fuzz_oiio_plugin left out")
endif()

# relight's .dome files: the strict JSON reader and the dome's fields.
ptmkit_fuzz_objects(ptmkit_fuzz_dome ${_core}/lights/dome.cpp)
ptmkit_fuzz_target(fuzz_dome fuzz_dome.cpp ptmkit_fuzz_dome ptmkit_fuzz_format)

# The web format's info.json / .dzi / .tzi parsers (first byte of an input chooses the parser).
ptmkit_fuzz_target(fuzz_web fuzz_web.cpp ptmkit_fuzz_web ptmkit_fuzz_format ptmkit_fuzz_relight)

file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/targets.txt "")
foreach(t ${PTMKIT_FUZZ_TARGETS})
  file(APPEND ${CMAKE_CURRENT_BINARY_DIR}/targets.txt "${t}\n")
endforeach()

# The seeds: the format tests' sample files (on the test-support library's PTMs), generated
# photos, and crops of the real test data.
add_executable(fuzz_make_seeds make_seeds.cpp ${_root}/tests/support/src/synthetic.cpp)
target_link_libraries(fuzz_make_seeds PRIVATE ptmkit_fuzz_photo_io ptmkit_fuzz_format ptmkit_fuzz_relight ptmkit_fuzz_web)
target_include_directories(fuzz_make_seeds PRIVATE ${_root}/tests/format ${_root}/tests/support/include)
if(TARGET ptmkit_fuzz_oiio_bridge)
  target_link_libraries(fuzz_make_seeds PRIVATE ptmkit_fuzz_oiio_bridge)
  target_compile_definitions(fuzz_make_seeds PRIVATE PTMKIT_FUZZ_WITH_OIIO=1)
endif()
