# SPDX-License-Identifier: Apache-2.0
# OpenImageIO plugin: .ptm (and HSH .rti) files as ordinary images for oiiotool, iinfo, idiff,
# iv, maketx and every program using OIIO. See README.md beside this file.
#
#   ptm.imageio.so     the plugin module OIIO loads from OIIO_LIBRARY_PATH (core linked in statically)
#   ptmkit::oiio_ptm   static library with the same code + one-call registration (register.hpp)
if(NOT OpenImageIO_FOUND)
  message(STATUS "ptmkit: OpenImageIO not found, oiio_plugin/ skipped")
  return()
endif()
if(OpenImageIO_VERSION VERSION_LESS 2.2)
  message(STATUS "ptmkit: OpenImageIO ${OpenImageIO_VERSION} is older than 2.2, oiio_plugin/ skipped")
  return()
endif()

# Where the module is installed; point OIIO_LIBRARY_PATH there (README.md).
set(PTMKIT_OIIO_PLUGIN_DIR ${CMAKE_INSTALL_LIBDIR}/ptmkit/oiio-plugins CACHE STRING
    "Install folder of ptm.imageio.so, relative to the prefix")
# The build tree keeps the module alone in its own folder, so OIIO_LIBRARY_PATH can point at it.
set(PTMKIT_OIIO_PLUGIN_BUILD_DIR ${PROJECT_BINARY_DIR}/oiio-plugins)

set(_ptm_dir ${CMAKE_CURRENT_SOURCE_DIR}/ptm.imageio)

# The reader/writer code, hidden-visibility and PIC, shared by the module and by programs
# that register the format themselves.
add_library(ptmkit_oiio_ptm STATIC
  ${_ptm_dir}/ptminput.cpp ${_ptm_dir}/ptmoutput.cpp ${_ptm_dir}/ptm_options.cpp ${_ptm_dir}/register.cpp)
add_library(ptmkit::oiio_ptm ALIAS ptmkit_oiio_ptm)
target_include_directories(ptmkit_oiio_ptm PUBLIC $<BUILD_INTERFACE:${_ptm_dir}>)
target_link_libraries(ptmkit_oiio_ptm PUBLIC OpenImageIO::OpenImageIO ptmkit::core
                      PRIVATE ptmkit_warnings)
set_target_properties(ptmkit_oiio_ptm PROPERTIES
  CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON POSITION_INDEPENDENT_CODE ON)

# The module: exactly "ptm.imageio.so", exporting only the OIIO plugin symbols.
add_library(ptm_imageio MODULE ${_ptm_dir}/ptm_plugin.cpp)
target_link_libraries(ptm_imageio PRIVATE ptmkit_oiio_ptm ptmkit_warnings)
set_target_properties(ptm_imageio PROPERTIES
  PREFIX "" OUTPUT_NAME "ptm.imageio" SUFFIX ".so"
  CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON
  LIBRARY_OUTPUT_DIRECTORY ${PTMKIT_OIIO_PLUGIN_BUILD_DIR})
# Keep the statically linked core (and its libstdc++ template instances) out of the dynamic
# symbol table, so it cannot clash with another copy of ptmkit in the host program.
target_link_options(ptm_imageio PRIVATE -Wl,--exclude-libs,ALL -Wl,--no-undefined)
install(TARGETS ptm_imageio LIBRARY DESTINATION ${PTMKIT_OIIO_PLUGIN_DIR})

if(PTMKIT_BUILD_TESTS AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/testsuite/CMakeLists.txt)
  enable_testing()  # the top level enables testing only after the glue folders are added
  add_subdirectory(testsuite)
endif()
if(PTMKIT_BUILD_BENCH AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/bench/CMakeLists.txt)
  add_subdirectory(bench)
endif()
