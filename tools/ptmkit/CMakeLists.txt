# SPDX-License-Identifier: Apache-2.0
# The ptmkit command-line tool. Each command is a cmd_<name>.cpp that registers itself.
# Only core + photo_io (libjpeg, libpng, libtiff) are linked: OpenImageIO is loaded on demand for
# EXR/TIFF coefficient and float images (oiio_module.cpp dlopen()s oiio_bridge/), so `ptmkit --version`
# and the common commands start fast (docs/cli.md). Its tests live in tests/cli/.
if(NOT TARGET ptmkit::photo_io)
  message(WARNING "ptmkit: ptmkit::photo_io is not built (PTMKIT_WITH_PHOTO_IO, libpng): the ptmkit tool is not built")
  return()
endif()
file(GLOB PTMKIT_TOOL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/commands/*.cpp)
add_executable(ptmkit ${PTMKIT_TOOL_SOURCES})
target_include_directories(ptmkit PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})  # commands/ include the tool's headers by name
target_link_libraries(ptmkit PRIVATE ptmkit::core ptmkit::photo_io ptmkit_warnings Threads::Threads JPEG::JPEG PNG::PNG
                      ${CMAKE_DL_LIBS})
target_compile_definitions(ptmkit PRIVATE PTMKIT_HAVE_PNG=1)
install(TARGETS ptmkit RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# Where the installed binary finds the bridge module: <bindir>/<this>/ptmkit/.
file(RELATIVE_PATH _ptmkit_bin_to_lib "/${CMAKE_INSTALL_BINDIR}" "/${CMAKE_INSTALL_LIBDIR}")
target_compile_definitions(ptmkit PRIVATE PTMKIT_BIN_TO_LIB="${_ptmkit_bin_to_lib}")

set(PTMKIT_TOOL_OUTPUT_DIR ${CMAKE_CURRENT_BINARY_DIR})
if(TARGET OpenImageIO::OpenImageIO)
  add_subdirectory(oiio_bridge)
  add_dependencies(ptmkit ptmkit_oiio_bridge)  # building the tool builds the module it loads
else()
  message(STATUS "ptmkit: OpenImageIO not found: EXR/TIFF input and output disabled")
endif()
