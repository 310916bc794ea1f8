# SPDX-License-Identifier: Apache-2.0
# ptmkit_oiio_bridge: a small shared module that the ptmkit tool dlopen()s for EXR/TIFF, so the
# tool itself never links OpenImageIO. Build tree: the module sits beside the ptmkit binary.
# Install tree: <prefix>/${CMAKE_INSTALL_LIBDIR}/ptmkit/, found relative to the binary.
add_library(ptmkit_oiio_bridge MODULE bridge.cpp)
target_link_libraries(ptmkit_oiio_bridge PRIVATE OpenImageIO::OpenImageIO ptmkit_warnings)
set_target_properties(ptmkit_oiio_bridge PROPERTIES
  PREFIX "lib"
  CXX_VISIBILITY_PRESET hidden
  LIBRARY_OUTPUT_DIRECTORY ${PTMKIT_TOOL_OUTPUT_DIR})
install(TARGETS ptmkit_oiio_bridge LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/ptmkit)
