# The ptmkit command-line tool. Each command is a cmd_<name>.cpp that registers itself.
# Only core + libjpeg + libpng are linked: commands that need OpenImageIO load it on demand
# (see oiio_bridge), so `ptmkit --version` and the common commands start fast.
file(GLOB PTMKIT_TOOL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(ptmkit ${PTMKIT_TOOL_SOURCES})
target_link_libraries(ptmkit PRIVATE ptmkit::core ptmkit_warnings Threads::Threads JPEG::JPEG)
if(PNG_FOUND)
  target_link_libraries(ptmkit PRIVATE PNG::PNG)
  target_compile_definitions(ptmkit PRIVATE PTMKIT_HAVE_PNG=1)
endif()
target_compile_definitions(ptmkit PRIVATE PTMKIT_VERSION="${PROJECT_VERSION}")
install(TARGETS ptmkit RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
