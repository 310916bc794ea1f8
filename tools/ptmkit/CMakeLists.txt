# SPDX-License-Identifier: Apache-2.0
# The ptmkit command-line tool: a library (ptmkit_tool) plus main.cpp and commands/cmd_<name>.cpp.
# Only core + photo_io (libjpeg, libpng, libtiff) are linked: OpenImageIO is loaded on demand for
# EXR/TIFF coefficient and float images (oiio_module.cpp dlopen()s oiio_bridge/), so `ptmkit --version`
# and the common commands start fast (docs/cli.md). Its tests live in tests/cli/.
if(NOT TARGET ptmkit::photo_io)
  message(WARNING "ptmkit: ptmkit::photo_io is not built (PTMKIT_WITH_PHOTO_IO, libpng): the ptmkit tool is not built")
  return()
endif()
# ptmkit_tool: the framework and the translation the commands share (cli, inputs, image files,
# the OIIO bridge loader). The executable is main.cpp plus commands/cmd_<name>.cpp, each of which
# registers itself (PTMKIT_COMMAND): adding a command adds one file there, nothing to list. The
# commands are compiled into the executable, not the library, so the linker keeps every registration.
file(GLOB PTMKIT_TOOL_LIBRARY_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(REMOVE_ITEM PTMKIT_TOOL_LIBRARY_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp)
add_library(ptmkit_tool STATIC ${PTMKIT_TOOL_LIBRARY_SOURCES})
target_include_directories(ptmkit_tool PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(ptmkit_tool PUBLIC ptmkit::core ptmkit::photo_io Threads::Threads JPEG::JPEG ${CMAKE_DL_LIBS}
                      PRIVATE ptmkit_warnings)

file(GLOB PTMKIT_COMMAND_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/commands/cmd_*.cpp)
add_executable(ptmkit main.cpp ${PTMKIT_COMMAND_SOURCES})
target_link_libraries(ptmkit PRIVATE ptmkit_tool ptmkit_warnings)
install(TARGETS ptmkit RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# Where the installed binary finds the bridge module: <bindir>/<this>/ptmkit/.
file(RELATIVE_PATH _ptmkit_bin_to_lib "/${CMAKE_INSTALL_BINDIR}" "/${CMAKE_INSTALL_LIBDIR}")
target_compile_definitions(ptmkit_tool PRIVATE PTMKIT_BIN_TO_LIB="${_ptmkit_bin_to_lib}")

set(PTMKIT_TOOL_OUTPUT_DIR ${CMAKE_CURRENT_BINARY_DIR})
if(TARGET OpenImageIO::OpenImageIO)
  add_subdirectory(oiio_bridge)
  add_dependencies(ptmkit ptmkit_oiio_bridge)  # building the tool builds the module it loads
else()
  message(STATUS "ptmkit: OpenImageIO not found: EXR/TIFF input and output disabled")
endif()
