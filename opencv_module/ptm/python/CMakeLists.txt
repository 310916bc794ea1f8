# SPDX-License-Identifier: Apache-2.0
# The Python module `ptmkit`: cv::ptm for numpy/cv2 code (pybind11 glue, ptmkit_module.cpp), built for
# the interpreter Python3_EXECUTABLE names. The top-level CMakeLists defaults it to Debian's
# /usr/bin/python3 (the one python3-numpy / python3-opencv serve); -DPython3_EXECUTABLE=... picks another.
option(PTMKIT_WITH_PYTHON "Build the Python module ptmkit (needs pybind11 and the Python headers)" ON)
set(PTMKIT_PYTHON_INSTALL_DIR "${CMAKE_INSTALL_LIBDIR}/python3/dist-packages" CACHE STRING
    "Where cmake --install puts the ptmkit Python module (relative to the prefix, or absolute)")
if(NOT PTMKIT_WITH_PYTHON)
  return()
endif()
find_package(Python3 COMPONENTS Interpreter Development.Module QUIET)
if(Python3_Development.Module_FOUND)
  find_package(pybind11 CONFIG QUIET)   # uses the Python3 found above
endif()
if(NOT Python3_Development.Module_FOUND OR NOT pybind11_FOUND)
  message(STATUS "ptmkit: no Python headers or no pybind11 (python3-dev, pybind11-dev): Python module ptmkit skipped")
  return()
endif()
message(STATUS "ptmkit: Python module ptmkit for ${Python3_EXECUTABLE} (${Python3_VERSION})")

pybind11_add_module(ptmkit_python MODULE ptmkit_module.cpp)
set(ptmkit_python_dir ${CMAKE_CURRENT_BINARY_DIR}/site)   # the import folder of the build tree
set_target_properties(ptmkit_python PROPERTIES OUTPUT_NAME ptmkit LIBRARY_OUTPUT_DIRECTORY ${ptmkit_python_dir})
target_link_libraries(ptmkit_python PRIVATE opencv_ptm ptmkit_warnings)
# params_fields.hpp: the parameter structs' field tables, shared with the module's sources.
target_include_directories(ptmkit_python PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../src)
install(TARGETS ptmkit_python LIBRARY DESTINATION ${PTMKIT_PYTHON_INSTALL_DIR} COMPONENT python)

if(PTMKIT_BUILD_TESTS)
  # Tests need numpy and cv2 in that interpreter (python3-numpy, python3-opencv).
  execute_process(COMMAND ${Python3_EXECUTABLE} -c "import numpy, cv2" RESULT_VARIABLE _ptmkit_py_deps
                  OUTPUT_QUIET ERROR_QUIET)
  if(NOT _ptmkit_py_deps EQUAL 0)
    message(STATUS "ptmkit: ${Python3_EXECUTABLE} lacks numpy or cv2: the Python tests are skipped")
    return()
  endif()
  set(_env "PYTHONPATH=${ptmkit_python_dir}" "${PTMKIT_TEST_ENV}")
  add_test(NAME python.ptmkit
           COMMAND ${Python3_EXECUTABLE} -m unittest -v test_ptmkit
           WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/test)
  set_tests_properties(python.ptmkit PROPERTIES ENVIRONMENT "${_env}" LABELS "opencv;python")
  add_test(NAME python.ptmkit_data
           COMMAND ${Python3_EXECUTABLE} test_ptmkit_data.py WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/test)
  set_tests_properties(python.ptmkit_data PROPERTIES ENVIRONMENT "${_env}" SKIP_RETURN_CODE 77
                       LABELS "opencv;python")

  # OpenCV's own Python generator on the module's headers, compared with this module (no drift from
  # cv2.ptm). The generator comes from Debian's OpenCV source (scripts/deps); without it: skipped.
  set(PTMKIT_OPENCV_PYTHON_GENERATOR "/usr/local/share/ptmkit-deps/opencv-python-generator" CACHE PATH
      "OpenCV's modules/python/src2 (gen2.py, hdr_parser.py, cv2_convert.*), of the OpenCV built against")
  find_file(PTMKIT_OPENCV_CORE_HPP opencv2/core.hpp HINTS ${OpenCV_INCLUDE_DIRS} NO_DEFAULT_PATH)
  add_test(NAME python.cv2_generator
           COMMAND ${Python3_EXECUTABLE} test_cv2_generator.py ${PTMKIT_OPENCV_PYTHON_GENERATOR} ${PTMKIT_OPENCV_CORE_HPP}
           WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/test)
  set_tests_properties(python.cv2_generator PROPERTIES ENVIRONMENT "${_env}" SKIP_RETURN_CODE 77
                       LABELS "opencv;python")

  # The OpenImageIO route: OIIO's Python binding reading PTMs through the plugin of this build.
  if(TARGET ptm_imageio)
    add_test(NAME python.oiio_route
             COMMAND ${Python3_EXECUTABLE} test_oiio_route.py WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/test)
    set_tests_properties(python.oiio_route PROPERTIES SKIP_RETURN_CODE 77 LABELS "opencv;python;oiio"
                         ENVIRONMENT "${_env};OIIO_LIBRARY_PATH=$<TARGET_FILE_DIR:ptm_imageio>")
  endif()

  # Corrupt files never crash a host or let an exception escape into it (fuzz/test_hosts.py: stock
  # oiiotool and OIIO's binding through the plugin, this module's readers, on the fuzz corpus).
  if(TARGET ptm_imageio)
    add_test(NAME python.hosts_corrupt_files COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/fuzz/test_hosts.py)
    set_tests_properties(python.hosts_corrupt_files PROPERTIES SKIP_RETURN_CODE 77 LABELS "python;oiio;fuzz"
                         ENVIRONMENT "${_env};OIIO_LIBRARY_PATH=$<TARGET_FILE_DIR:ptm_imageio>")
  endif()

  # What users get: the module as cmake --install lays it out, imported from there alone.
  set(_prefix ${CMAKE_CURRENT_BINARY_DIR}/install_test)
  add_test(NAME python.ptmkit_installed
           COMMAND ${CMAKE_COMMAND} -DPREFIX=${_prefix} -DBUILD_DIR=${CMAKE_BINARY_DIR}
                   -DPYTHON=${Python3_EXECUTABLE} -DSUBDIR=${PTMKIT_PYTHON_INSTALL_DIR}
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/test/install_and_import.cmake)
  set_tests_properties(python.ptmkit_installed PROPERTIES LABELS "opencv;python")

  # The Python sample on the C++ samples' generated capture (lights from the .lp and from the sphere).
  set(_work ${CMAKE_CURRENT_BINARY_DIR}/../sample_run)
  foreach(lights lp sphere)
    if(lights STREQUAL "lp")
      set(_arg --lights=${_work}/capture/lights.lp)
    else()
      set(_arg --sphere=${_work}/capture/sphere)
    endif()
    add_test(NAME python.sample_fit_relight_synthesize_${lights}
             COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/../samples/python/fit_relight_synthesize.py
                     ${_work}/capture ${_work}/python_${lights} ${_arg} --size=96 --block=24)
    set_tests_properties(python.sample_fit_relight_synthesize_${lights} PROPERTIES ENVIRONMENT "${_env}"
                         FIXTURES_REQUIRED ptm_sample_inputs LABELS "opencv;python")
  endforeach()
endif()
