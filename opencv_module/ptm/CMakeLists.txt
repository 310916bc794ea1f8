# SPDX-License-Identifier: Apache-2.0
# cv::ptm — Polynomial Texture Maps over cv::Mat. One CMakeLists for two builds (README.md):
#  1. inside an OpenCV source build (OPENCV_EXTRA_MODULES_PATH=<ptmkit>/opencv_module, a folder of
#     module folders like opencv_contrib/modules): ocv_define_module, tests on OpenCV's ts, cv2.ptm;
#  2. standalone inside the ptmkit build, against an installed OpenCV (Debian's 4.6): target opencv_ptm,
#     alias ptmkit::opencv_ptm, installed and exported with the rest of ptmkit.
# The module only converts between cv::Mat and core types; everything else is done by ptmkit::core.
set(the_description "Polynomial Texture Maps: fitting, relighting, .ptm files, reflectance texture synthesis")

if(COMMAND ocv_define_module)
  # ---- 1. OpenCV source build ----
  # OpenCV reads this file twice: a first pass that only registers the module (ocv_define_module
  # returns there) and a second that creates the targets. ptmkit's core comes from the ptmkit checkout
  # the module sits in (built from source, static, inside opencv_ptm), or, with -Dptmkit_DIR=..., from an
  # installed ptmkit's package component "core" — which does not load an installed OpenCV.
  get_filename_component(_ptm_checkout "${CMAKE_CURRENT_LIST_DIR}/../.." ABSOLUTE)
  set(_ptm_core_from_source OFF)
  if(NOT DEFINED ptmkit_DIR AND EXISTS "${_ptm_checkout}/core/CMakeLists.txt")
    set(_ptm_core_from_source ON)
  elseif(NOT TARGET ptmkit::core)
    find_package(ptmkit 0.1 CONFIG COMPONENTS core QUIET)
    if(NOT ptmkit_FOUND)
      message(STATUS "opencv_ptm: ptmkit's core not found (ptmkit_DIR=${ptmkit_DIR}): module disabled")
      ocv_module_disable(ptm)
    endif()
  endif()
  if(NOT BUILD_SHARED_LIBS)
    # A static opencv_ptm would export its link to ptmkit's core into OpenCVModules.cmake.
    message(STATUS "opencv_ptm: needs BUILD_SHARED_LIBS=ON (the core is linked into libopencv_ptm): module disabled")
    ocv_module_disable(ptm)
  endif()
  # perf/ uses Google Benchmark, not OpenCV's ts perf framework: keep ocv_add_perf_tests away from it.
  set(BUILD_PERF_TESTS OFF)
  ocv_define_module(ptm opencv_core WRAP python)
  # Only the second pass gets here. The core from the checkout: static and position-independent
  # (inside libopencv_ptm, so nothing of ptmkit is installed), without ptmkit's glue, tests or
  # install rules (PTMKIT_CORE_ONLY). A function, so the two settings stay out of this module's scope.
  function(ptm_add_core_from_source checkout)
    set(BUILD_SHARED_LIBS OFF)
    set(PTMKIT_CORE_ONLY ON)
    add_subdirectory("${checkout}" "${CMAKE_BINARY_DIR}/ptmkit" EXCLUDE_FROM_ALL)
  endfunction()
  if(_ptm_core_from_source AND NOT TARGET ptmkit::core)
    ptm_add_core_from_source("${_ptm_checkout}")
  endif()
  ocv_target_link_libraries(${the_module} PRIVATE ptmkit::core)
  # The sources include core headers (C++20); the public headers stay C++11/17-clean.
  set_target_properties(${the_module} PROPERTIES CXX_STANDARD 20)
  if(TARGET opencv_test_ptm)
    # The tests compare against the core directly, so they include core (C++20) headers too.
    ocv_target_link_libraries(opencv_test_ptm PRIVATE ptmkit::core)
    set_target_properties(opencv_test_ptm PROPERTIES CXX_STANDARD 20)
    target_compile_definitions(opencv_test_ptm PRIVATE CV_PTM_WITH_OPENCV_TS=1
                               PTMKIT_TEST_DATA_DEFAULT="${_ptm_checkout}/../shared/data")
  endif()
  return()
endif()

# ---- 2. Standalone, inside the ptmkit build ----
# Reset first, so a reconfigure without OpenCV does not keep exporting the module's dependency.
set(PTMKIT_EXPORTS_OPENCV OFF CACHE INTERNAL "ptmkit::opencv_ptm is exported (the package's opencv_ptm component)")
if(NOT OpenCV_FOUND)
  message(STATUS "ptmkit: OpenCV (core, imgproc, imgcodecs) not found, opencv_module/ skipped")
  return()
endif()
file(GLOB ptm_module_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(opencv_ptm ${ptm_module_sources})
add_library(ptmkit::opencv_ptm ALIAS opencv_ptm)
# OUTPUT_NAME keeps the file name from clashing with a real OpenCV module of an OpenCV install.
set_target_properties(opencv_ptm PROPERTIES EXPORT_NAME opencv_ptm OUTPUT_NAME ptmkit_opencv_ptm)
target_include_directories(opencv_ptm
  PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(opencv_ptm PUBLIC opencv_core PRIVATE ptmkit::core
                      $<BUILD_INTERFACE:ptmkit_warnings> $<BUILD_INTERFACE:ptmkit_arch>)
install(TARGETS opencv_ptm EXPORT ptmkitOpenCVTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/opencv2 DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
# Read by cmake/PtmkitPackage.cmake: the package has the component opencv_ptm (which finds OpenCV).
set(PTMKIT_EXPORTS_OPENCV ON CACHE INTERNAL "ptmkit::opencv_ptm is exported (the package's opencv_ptm component)")

# Samples: headless command-line programs using only the public API (+ imgcodecs).
file(GLOB ptm_module_samples CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/samples/*.cpp)
foreach(src ${ptm_module_samples})
  get_filename_component(name ${src} NAME_WE)
  add_executable(example_ptm_${name} ${src})
  target_link_libraries(example_ptm_${name} PRIVATE opencv_ptm opencv_imgcodecs opencv_imgproc ptmkit_warnings)
endforeach()

if(PTMKIT_BUILD_TESTS)
  find_package(GTest REQUIRED)
  include(GoogleTest)
  file(GLOB ptm_module_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test/test_*.cpp)
  list(REMOVE_ITEM ptm_module_tests ${CMAKE_CURRENT_SOURCE_DIR}/test/test_cxx17.cpp)
  # Public headers must compile as C++17 too: one test TU built with that standard.
  add_library(opencv_ptm_test_cxx17 OBJECT test/test_cxx17.cpp)
  set_target_properties(opencv_ptm_test_cxx17 PROPERTIES CXX_STANDARD 17 CXX_EXTENSIONS OFF)
  target_compile_definitions(opencv_ptm_test_cxx17 PRIVATE PTM_EXPECT_CPLUSPLUS=201703L)
  target_include_directories(opencv_ptm_test_cxx17 PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/test)
  target_link_libraries(opencv_ptm_test_cxx17 PRIVATE opencv_ptm opencv_imgcodecs opencv_imgproc GTest::gtest
                        ptmkit_warnings)

  add_executable(opencv_test_ptm ${ptm_module_tests} $<TARGET_OBJECTS:opencv_ptm_test_cxx17>)
  target_include_directories(opencv_test_ptm PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/test)
  # ptmkit::core is linked so tests can compare the module against the core directly.
  target_link_libraries(opencv_test_ptm PRIVATE opencv_ptm ptmkit::core opencv_imgcodecs opencv_imgproc
                        GTest::gtest ptmkit_warnings Threads::Threads)
  target_compile_definitions(opencv_test_ptm PRIVATE PTMKIT_TEST_DATA_DEFAULT="${PTMKIT_TEST_DATA_DIR}")
  gtest_discover_tests(opencv_test_ptm DISCOVERY_TIMEOUT 60
    PROPERTIES LABELS opencv ENVIRONMENT "${PTMKIT_TEST_ENV}")

  # The samples, run briefly on inputs generated by misc/make_sample_inputs.cpp: generate ->
  # fit (lights from a file and from a chrome sphere) -> relight to PNGs -> synthesize a tile.
  add_executable(ptm_make_sample_inputs misc/make_sample_inputs.cpp)
  target_link_libraries(ptm_make_sample_inputs PRIVATE opencv_ptm opencv_imgcodecs ptmkit_warnings)
  set(work ${CMAKE_CURRENT_BINARY_DIR}/sample_run)
  add_test(NAME opencv_ptm_sample_inputs
           COMMAND ptm_make_sample_inputs ${work}/capture)
  add_test(NAME opencv_ptm_sample_fit_lights
           COMMAND example_ptm_fit_captures ${work}/capture ${work}/fitted.ptm --lights=${work}/capture/lights.lp)
  add_test(NAME opencv_ptm_sample_fit_sphere
           COMMAND example_ptm_fit_captures ${work}/capture ${work}/fitted_sphere.ptm
                   --sphere=${work}/capture/sphere --threads=2)
  add_test(NAME opencv_ptm_sample_relight
           COMMAND example_ptm_relight ${work}/fitted.ptm ${work}/relit --count=4 --mode=specular --normals)
  add_test(NAME opencv_ptm_sample_synthesize
           COMMAND example_ptm_synthesize_texture ${work}/fitted.ptm ${work}/tile.ptm --size=96 --block=24
                   --tileable --seed=3 --preview=${work}/tile.png)
  set_tests_properties(opencv_ptm_sample_inputs PROPERTIES FIXTURES_SETUP ptm_sample_inputs LABELS "opencv")
  set_tests_properties(opencv_ptm_sample_fit_lights PROPERTIES FIXTURES_REQUIRED ptm_sample_inputs
                       FIXTURES_SETUP ptm_sample_fitted LABELS "opencv")
  set_tests_properties(opencv_ptm_sample_fit_sphere PROPERTIES FIXTURES_REQUIRED ptm_sample_inputs LABELS "opencv")
  set_tests_properties(opencv_ptm_sample_relight opencv_ptm_sample_synthesize PROPERTIES
                       FIXTURES_REQUIRED "ptm_sample_inputs;ptm_sample_fitted" LABELS "opencv")
endif()

# The in-tree route, built and tested for real: OpenCV's source (Debian's) with this module added,
# opencv_test_ptm on ts and the Python tests on cv2.ptm. Tens of minutes and root (apt): label long.
if(PTMKIT_BUILD_TESTS)
  add_test(NAME opencv.contrib_check
           COMMAND ${PROJECT_SOURCE_DIR}/scripts/opencv-contrib-check --work ${CMAKE_BINARY_DIR}/opencv-contrib-check)
  set_tests_properties(opencv.contrib_check PROPERTIES LABELS "opencv;long" TIMEOUT 10800 RUN_SERIAL ON)
endif()

# The Python module ptmkit (pybind11) and its tests.
add_subdirectory(python)

# Benchmarks: the module against the core directly, in the same run (ratio reported).
if(PTMKIT_BUILD_BENCH)
  find_package(benchmark QUIET)
  if(benchmark_FOUND)
    file(GLOB ptm_module_perf CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/perf/perf_*.cpp)
    add_executable(opencv_perf_ptm ${ptm_module_perf})
    target_include_directories(opencv_perf_ptm PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/perf)
    target_link_libraries(opencv_perf_ptm PRIVATE opencv_ptm ptmkit::core benchmark::benchmark_main
                          ptmkit_warnings ptmkit_arch)
    target_compile_definitions(opencv_perf_ptm PRIVATE PTMKIT_TEST_DATA_DEFAULT="${PTMKIT_TEST_DATA_DIR}")
  endif()
endif()
