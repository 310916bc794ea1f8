# SPDX-License-Identifier: Apache-2.0
# The real-time relighting viewer: web assets (index.html, *.js) embedded into the ptmkit binary
# for `ptmkit view`, the texture packing and the local static server (ptmkit_viewer), and the
# tests: C++ unit tests (label viewer) and the browser tests in headless Chromium (label browser).
if(NOT TARGET ptmkit)
  message(STATUS "ptmkit viewer: the ptmkit tool is not built, so neither is `ptmkit view`")
  return()
endif()

set(PTMKIT_VIEWER_ASSETS
  ${CMAKE_CURRENT_SOURCE_DIR}/index.html
  ${CMAKE_CURRENT_SOURCE_DIR}/viewer.js
  ${CMAKE_CURRENT_SOURCE_DIR}/shaders.js
  ${CMAKE_CURRENT_SOURCE_DIR}/material.js
  ${CMAKE_CURRENT_SOURCE_DIR}/meshes.js
  ${CMAKE_CURRENT_SOURCE_DIR}/png.js)
set(_assets_cpp ${CMAKE_CURRENT_BINARY_DIR}/viewer_assets.cpp)
add_custom_command(OUTPUT ${_assets_cpp}
  COMMAND ${CMAKE_COMMAND} -DOUTPUT=${_assets_cpp} "-DASSETS=${PTMKIT_VIEWER_ASSETS}"
          -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/embed_assets.cmake
  DEPENDS ${PTMKIT_VIEWER_ASSETS} ${CMAKE_CURRENT_SOURCE_DIR}/cmake/embed_assets.cmake
  COMMENT "Embedding the viewer's web assets" VERBATIM)

# The 2D page of published web RTI folders (index.html with its scripts inlined; web_page.cpp).
set(PTMKIT_VIEWER2D_ASSETS
  ${CMAKE_CURRENT_SOURCE_DIR}/viewer2d.html
  ${CMAKE_CURRENT_SOURCE_DIR}/webrti.js
  ${CMAKE_CURRENT_SOURCE_DIR}/viewer2d.js)
set(_assets2d_cpp ${CMAKE_CURRENT_BINARY_DIR}/viewer2d_assets.cpp)
add_custom_command(OUTPUT ${_assets2d_cpp}
  COMMAND ${CMAKE_COMMAND} -DOUTPUT=${_assets2d_cpp} "-DASSETS=${PTMKIT_VIEWER2D_ASSETS}" -DFUNCTION=webAssets2d
          -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/embed_assets.cmake
  DEPENDS ${PTMKIT_VIEWER2D_ASSETS} ${CMAKE_CURRENT_SOURCE_DIR}/cmake/embed_assets.cmake
  COMMENT "Embedding the 2D viewer's web assets" VERBATIM)

add_library(ptmkit_viewer STATIC src/viewer/textures.cpp src/viewer/static_server.cpp src/viewer/web_page.cpp
            ${_assets_cpp} ${_assets2d_cpp})
target_include_directories(ptmkit_viewer PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(ptmkit_viewer PUBLIC ptmkit::core PRIVATE ptmkit_warnings Threads::Threads)
# Enables `ptmkit view` (tools/ptmkit/commands/cmd_view.cpp) and the page publish adds (publish_extras.cpp).
target_link_libraries(ptmkit_tool PUBLIC ptmkit_viewer)
target_compile_definitions(ptmkit_tool PUBLIC PTMKIT_HAVE_VIEWER=1)

if(NOT PTMKIT_BUILD_TESTS)
  return()
endif()
enable_testing()
find_package(GTest REQUIRED)
include(GoogleTest)

# Unit tests: texture packing (exact round trip), metadata, embedded assets, the HTTP server.
add_executable(test_viewer tests/test_viewer.cpp)
target_link_libraries(test_viewer PRIVATE ptmkit_viewer GTest::gtest_main ptmkit_warnings Threads::Threads)
gtest_discover_tests(test_viewer DISCOVERY_TIMEOUT 60 PROPERTIES LABELS viewer)

# Browser tests: synthetic PTMs and their CPU relighting come from this helper.
add_executable(viewer_fixture tests/fixture.cpp)
target_link_libraries(viewer_fixture PRIVATE ptmkit::core ptmkit_warnings)
# The 2D mode's tests: synthetic web RTI folders in every layout, of any size.
add_executable(viewer_web_fixture tests/web_fixture.cpp)
target_link_libraries(viewer_web_fixture PRIVATE ptmkit::core JPEG::JPEG ptmkit_warnings)
# One CTest entry per browser suite (run_browser_tests.sh skips with 77 without Chromium or Node).
function(ptmkit_browser_test name script labels timeout extra_env)
  add_test(NAME ${name}
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tests/run_browser_tests.sh
            $<TARGET_FILE:ptmkit> $<TARGET_FILE:viewer_fixture> ${CMAKE_CURRENT_BINARY_DIR}/browser
            $<TARGET_FILE:viewer_web_fixture> ${script})
  set_tests_properties(${name} PROPERTIES LABELS "${labels}" SKIP_RETURN_CODE 77 TIMEOUT ${timeout}
    ENVIRONMENT "${PTMKIT_TEST_ENV}${extra_env}")
endfunction()
ptmkit_browser_test(viewer_browser browser.test.js browser 600 "")
ptmkit_browser_test(viewer_browser2d browser2d.test.js browser 600 "")
# The 8192 x 8192 published folder (its making dominates): label long as well.
ptmkit_browser_test(viewer_browser_long browser2d.test.js "browser;long" 900 ";VIEWER_LONG=1;VIEWER_TEST_PATTERN=8192")
