# SPDX-License-Identifier: Apache-2.0
cmake_minimum_required(VERSION 3.21)  # PROJECT_IS_TOP_LEVEL
project(ptmkit VERSION 0.1.0 DESCRIPTION "Reflectance-function textures: PTM fitting, I/O, relighting, synthesis"
        LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

list(APPEND CMAKE_MODULE_PATH ${PROJECT_SOURCE_DIR}/cmake)
include(GNUInstallDirs)
include(PtmkitOptions)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(JPEG REQUIRED)
find_package(Threads REQUIRED)

add_subdirectory(core)
# The OpenCV module builds the core alone inside an OpenCV source tree (opencv_module/ptm/CMakeLists.txt).
if(PTMKIT_CORE_ONLY)
  return()
endif()
if(PTMKIT_BUILD_TESTS)
  enable_testing()  # before the parts: each registers its own tests
endif()

# Optional glue layers: each switches itself off (with a message) when its framework is absent.
find_package(OpenImageIO CONFIG QUIET)
find_package(OpenCV QUIET COMPONENTS core imgproc imgcodecs)
find_package(PNG QUIET)

# Debian's interpreter, not a pyenv/venv python3 first on PATH: the Python module is built for it and
# the Python tests need its python3-numpy / python3-opencv. -DPython3_EXECUTABLE=... chooses another.
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python interpreter (module ptmkit, Python tests)")
endif()

# The synthetic PTMs of every test suite and benchmark (ptm_test/synthetic.hpp).
if(PTMKIT_BUILD_TESTS OR PTMKIT_BUILD_BENCH)
  add_subdirectory(tests/support)
endif()

# photo_io first: the tool, the samples and the fit tests use it.
set(PTMKIT_EXPORTS_PHOTO_IO OFF CACHE INTERNAL "ptmkit::photo_io is exported")
# opencv_module/ is a folder of OpenCV module folders (OpenCV's OPENCV_EXTRA_MODULES_PATH convention).
foreach(dir photo_io oiio_plugin opencv_module/ptm tools samples viewer)
  string(REGEX REPLACE "/.*" "" part ${dir})
  string(TOUPPER ${part} PART)
  option(PTMKIT_WITH_${PART} "Build ${part}/" ON)
  if(PTMKIT_WITH_${PART} AND EXISTS ${PROJECT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()

if(PTMKIT_BUILD_TESTS)
  add_subdirectory(tests)
endif()
if(PTMKIT_BUILD_BENCH AND EXISTS ${PROJECT_SOURCE_DIR}/bench/CMakeLists.txt)
  add_subdirectory(bench)
endif()
if(PROJECT_IS_TOP_LEVEL AND EXISTS ${PROJECT_SOURCE_DIR}/fuzz/CMakeLists.txt)
  add_subdirectory(fuzz)
endif()

include(PtmkitPackage)
