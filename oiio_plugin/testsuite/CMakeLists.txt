# SPDX-License-Identifier: Apache-2.0
# Tests of the plugin, label "oiio":
#   test_oiio_plugin    in-process GoogleTest suite (dlopen of the module, registration, reads from
#                       many threads, the writer, option parsing)
#   oiio.<case>         black-box runs of iinfo / oiiotool / iconvert / idiff / python3 (runtest.py)
#   oiio.iv             iv under Xvfb with a screenshot (iv_screenshot.sh)
find_package(GTest REQUIRED)
include(GoogleTest)

add_executable(ptm_oiio_testtool ptm_oiio_testtool.cpp)
target_link_libraries(ptm_oiio_testtool PRIVATE ptmkit::core ptmkit_test_support OpenImageIO::OpenImageIO ptmkit_warnings)

if(PTMKIT_SANITIZE)
  # The stock OIIO tools are not instrumented: they cannot load a sanitized module.
  message(STATUS "ptmkit: sanitizer build, the OIIO plugin's tests are not registered")
  return()
endif()

add_executable(test_oiio_plugin plugin_test.cpp)
target_link_libraries(test_oiio_plugin PRIVATE ptmkit_oiio_ptm ptmkit_test_support GTest::gtest_main ptmkit_warnings ${CMAKE_DL_LIBS}
                      Threads::Threads)
target_compile_definitions(test_oiio_plugin PRIVATE PTMKIT_OIIO_MODULE="$<TARGET_FILE:ptm_imageio>"
                           PTMKIT_TEST_DATA_DEFAULT="${PTMKIT_TEST_DATA_DIR}")
add_dependencies(test_oiio_plugin ptm_imageio)
# No OIIO_LIBRARY_PATH: the in-process tests rely on registerPtmFormat() (and dlopen the module by path).
gtest_discover_tests(test_oiio_plugin DISCOVERY_TIMEOUT 60
  PROPERTIES LABELS oiio ENVIRONMENT "${PTMKIT_TEST_ENV}")

find_package(Python3 COMPONENTS Interpreter)
find_program(PTMKIT_OIIOTOOL oiiotool)
if(NOT Python3_Interpreter_FOUND OR NOT PTMKIT_OIIOTOOL)
  message(STATUS "ptmkit: python3 or the OpenImageIO tools are missing, the plugin's tool tests are skipped")
  return()
endif()

# The Python binding is built for the system interpreter, which may not be the first python3 on PATH.
set(_oiio_python "")
foreach(candidate ${Python3_EXECUTABLE} /usr/bin/python3)
  execute_process(COMMAND ${candidate} -c "import OpenImageIO" RESULT_VARIABLE _rc OUTPUT_QUIET ERROR_QUIET)
  if(_rc EQUAL 0)
    set(_oiio_python ${candidate})
    break()
  endif()
endforeach()
if(NOT _oiio_python)
  message(STATUS "ptmkit: no python3 can import OpenImageIO (python3-openimageio), oiio.python will skip")
endif()

# Each case starts a handful of OIIO processes (~0.5 s of CPU each); the exhaustive ones are "long".
set(_long_cases corrupt_all_tools)
foreach(case info relight tablet query coefficients roundtrip roundtrip_tablet corrupt python corrupt_all_tools)
  add_test(NAME oiio.${case}
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/runtest.py ${case}
            --testtool $<TARGET_FILE:ptm_oiio_testtool> --plugin-dir ${PTMKIT_OIIO_PLUGIN_BUILD_DIR}
            --ref-dir ${CMAKE_CURRENT_SOURCE_DIR}/ref --work ${CMAKE_CURRENT_BINARY_DIR}/work/${case}
            --data "${PTMKIT_TEST_DATA_DIR}" --python "${_oiio_python}")
  set(_labels oiio)
  if(case IN_LIST _long_cases)
    list(APPEND _labels long)
  endif()
  set_tests_properties(oiio.${case} PROPERTIES LABELS "${_labels}" SKIP_RETURN_CODE 77 TIMEOUT 300
    ENVIRONMENT "OIIO_LIBRARY_PATH=${PTMKIT_OIIO_PLUGIN_BUILD_DIR}")
endforeach()

add_test(NAME oiio.iv COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/iv_screenshot.sh
         ${PTMKIT_OIIO_PLUGIN_BUILD_DIR} $<TARGET_FILE:ptm_oiio_testtool> ${CMAKE_CURRENT_BINARY_DIR}/work/iv)
# iv takes several seconds to start under Xvfb (more on a loaded machine).
set_tests_properties(oiio.iv PROPERTIES LABELS "oiio;long" SKIP_RETURN_CODE 77 TIMEOUT 240)
