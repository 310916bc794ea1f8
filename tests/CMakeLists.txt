# SPDX-License-Identifier: Apache-2.0
# GoogleTest suites, one executable per core concept (tests/<concept>/*.cpp), discovered by CTest.
# Labels: every core suite carries "core" (the sanitizer build runs those); slow suites add "long".
find_package(GTest REQUIRED)
include(GoogleTest)

# The suites' common link: GoogleTest, the core and the test support (tests/support: its headers
# ptm_test/*.hpp, namespace ptm::test).
add_library(ptmkit_test_common INTERFACE)
target_link_libraries(ptmkit_test_common INTERFACE GTest::gtest_main ptmkit::core ptmkit_test_support ptmkit_warnings
                      Threads::Threads)
target_compile_definitions(ptmkit_test_common INTERFACE
  PTMKIT_TEST_DATA_DEFAULT="${PTMKIT_TEST_DATA_DIR}" PTMKIT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# Tests that call kernels through core/src's tables must see every level's table, as core does.
if(PTMKIT_HAVE_X86_LEVELS)
  target_compile_definitions(ptmkit_test_common INTERFACE PTMKIT_SIMD_X86)
endif()

# ptmkit_add_test_suite(<concept> [LABELS ...] [LIBS ...]): tests/<concept>/*.cpp -> test_<concept>.
function(ptmkit_add_test_suite concept)
  cmake_parse_arguments(ARG "" "" "LABELS;LIBS" ${ARGN})
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${concept}/*.cpp)
  if(NOT sources)
    return()
  endif()
  add_executable(test_${concept} ${sources})
  target_link_libraries(test_${concept} PRIVATE ptmkit_test_common ${ARG_LIBS})
  # Internal headers of core are visible to its own tests (fast paths vs references).
  target_include_directories(test_${concept} PRIVATE ${PROJECT_SOURCE_DIR}/core/src)
  gtest_discover_tests(test_${concept} DISCOVERY_TIMEOUT 60
    PROPERTIES LABELS "${ARG_LABELS}" ENVIRONMENT "${PTMKIT_TEST_ENV}")
endfunction()

foreach(concept model format relight fit basis synth search render material)
  ptmkit_add_test_suite(${concept} LABELS core)
endforeach()

# The web RTI suite's OpenLIME reference decodes the plane JPEGs itself (libjpeg).
ptmkit_add_test_suite(web LABELS core LIBS JPEG::JPEG)

if(TARGET test_material)
  target_link_libraries(test_material PRIVATE Eigen3::Eigen)
endif()

# The fitting suite decodes the real PNG captures with ptmkit::photo_io (core itself has no PNG).
if(TARGET test_fit AND TARGET ptmkit::photo_io)
  target_link_libraries(test_fit PRIVATE ptmkit::photo_io Eigen3::Eigen)
  target_compile_definitions(test_fit PRIVATE PTMKIT_TEST_HAVE_PHOTO_IO=1)
endif()

# ptmkit::photo_io's decoders (label photo_io); the tests encode their files with the codec libraries.
if(TARGET ptmkit::photo_io)
  find_package(TIFF QUIET)
  ptmkit_add_test_suite(photo_io LABELS photo_io LIBS ptmkit::photo_io JPEG::JPEG PNG::PNG)
  if(TIFF_FOUND)
    target_link_libraries(test_photo_io PRIVATE TIFF::TIFF)
    target_compile_definitions(test_photo_io PRIVATE PTMKIT_HAVE_TIFF=1)
  endif()
endif()

# The kernels compiled per SIMD level define no mergeable symbol another level could pick up.
if(CMAKE_NM)
  foreach(level ${PTMKIT_SIMD_LEVELS})
    add_test(NAME simd.kernel_symbols.${level}
             COMMAND ${CMAKE_COMMAND} -DNM=${CMAKE_NM} -DLEVEL=${level}
                     "-DOBJECTS=$<JOIN:$<TARGET_OBJECTS:ptmkit_core_kernels_${level}>,|>"
                     -P ${PROJECT_SOURCE_DIR}/cmake/CheckKernelSymbols.cmake)
  endforeach()
endif()

# Suites owned by other layers register themselves from their own folders.
foreach(extra install cli gltf)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${extra}/CMakeLists.txt)
    add_subdirectory(${extra})
  endif()
endforeach()

# The maintainer's guide against the tree (docs/architecture.md: headers, folders, named paths).
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  add_test(NAME house.guide COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/house/check_guide.py
                                    ${PROJECT_SOURCE_DIR})
  set_tests_properties(house.guide PROPERTIES LABELS house)
endif()
