# SPDX-License-Identifier: Apache-2.0
# Tests of the ptmkit tool: Python unittest scripts run the built binary on small PTMs and a capture
# made by make_fixtures (and on the shared real data when PTMKIT_TEST_DATA is set), each test class
# one CTest test (cli.info, cli.relight, ...); and the tool's C++ tests. Label "cli".
if(NOT TARGET ptmkit)
  return()
endif()
add_executable(ptmkit_cli_fixtures make_fixtures.cpp)
target_link_libraries(ptmkit_cli_fixtures PRIVATE ptmkit::core ptmkit_warnings)

set(_fixture_dir ${CMAKE_CURRENT_BINARY_DIR}/fixtures)
file(MAKE_DIRECTORY ${_fixture_dir})
add_test(NAME cli.fixtures COMMAND ptmkit_cli_fixtures ${_fixture_dir})
set_tests_properties(cli.fixtures PROPERTIES FIXTURES_SETUP ptmkit_cli LABELS cli)

# samples/fit_ptm on the fixtures' capture (texture.ptm relit at 16 lights): the .lp names the
# photos. Fitting photos made from a PTM recovers it within the 8-bit rounding: under one level.
if(TARGET sample_fit_ptm)
  add_test(NAME cli.sample_fit_ptm
           COMMAND sample_fit_ptm ${_fixture_dir}/capture/lights.lp ${CMAKE_CURRENT_BINARY_DIR}/sample_fit.ptm)
  set_tests_properties(cli.sample_fit_ptm PROPERTIES FIXTURES_REQUIRED ptmkit_cli LABELS "cli;samples"
                       PASS_REGULAR_EXPRESSION "file RMSE: 0\\.[0-9]+ levels")
endif()

# Where the install tree puts the bridge relative to the binary (tools/ptmkit/CMakeLists.txt).
file(RELATIVE_PATH _bin_to_lib "/${CMAKE_INSTALL_BINDIR}" "/${CMAKE_INSTALL_LIBDIR}")
set(_bridge "")
if(TARGET ptmkit_oiio_bridge)
  set(_bridge "$<TARGET_FILE:ptmkit_oiio_bridge>")
endif()

# Coefficient EXR/TIFF writers against their reader and `ptmkit info` (a C++ suite on the tool's
# library, ptmkit_tool).
add_executable(test_ptmkit_coefficient_files test_coefficient_files.cpp)
target_link_libraries(test_ptmkit_coefficient_files PRIVATE ptmkit_tool ptmkit_test_common)
target_compile_definitions(test_ptmkit_coefficient_files PRIVATE PTMKIT_TOOL="$<TARGET_FILE:ptmkit>")
add_dependencies(test_ptmkit_coefficient_files ptmkit)
add_test(NAME cli.coefficient_files COMMAND test_ptmkit_coefficient_files)
set_tests_properties(cli.coefficient_files PROPERTIES LABELS cli)
if(TARGET ptmkit_oiio_bridge)  # the module is not beside this test's executable: name it
  set_tests_properties(cli.coefficient_files PROPERTIES ENVIRONMENT "PTMKIT_OIIO_BRIDGE=$<TARGET_FILE:ptmkit_oiio_bridge>")
endif()

find_package(Python3 COMPONENTS Interpreter)
if(NOT Python3_Interpreter_FOUND)
  message(STATUS "tests/cli: python3 not found: the ptmkit end-to-end (Python) tests are disabled")
  return()
endif()

# One CTest test cli.<suite> per `class Test_<suite>` of the scripts, found here (a new command's
# suite needs no line in this file): test_cli.py the commands that read PTMs; test_pipeline.py the
# ones that make them (fit, lights, synth, apply-map, demo, view) and the real-data pipeline;
# test_safety.py inputs that are never outputs, corrupt photos, interrupted writes (docs/cli.md);
# test_web.py ptmkit publish and the commands on web RTI folders.
foreach(_script test_cli.py test_pipeline.py test_safety.py test_web.py)
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${_script})
  file(STRINGS ${CMAKE_CURRENT_SOURCE_DIR}/${_script} _classes REGEX "^class Test_[A-Za-z0-9_]+")
  foreach(_class ${_classes})
    string(REGEX REPLACE "^class Test_([A-Za-z0-9_]+).*" "\\1" suite "${_class}")
    add_test(NAME cli.${suite}
      COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/${_script} -v Test_${suite})
    set_tests_properties(cli.${suite} PROPERTIES
      FIXTURES_REQUIRED ptmkit_cli LABELS cli TIMEOUT 120
      ENVIRONMENT "PTMKIT_BIN=$<TARGET_FILE:ptmkit>;PTMKIT_FIXTURES=${_fixture_dir};${PTMKIT_TEST_ENV};PTMKIT_BRIDGE_MODULE=${_bridge};PTMKIT_BIN_TO_LIB=${_bin_to_lib}"
      SKIP_REGULAR_EXPRESSION "skipped 'PTMKIT_TEST_DATA")
  endforeach()
endforeach()
set_tests_properties(cli.interrupt_long PROPERTIES LABELS "cli;long" TIMEOUT 600)
set_tests_properties(cli.web_realdata PROPERTIES TIMEOUT 300)  # refits of a 512² folder
