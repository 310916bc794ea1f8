# The ptmkit command-line tool. Each command is a cmd_<name>.cpp that registers itself.
# Only core + libjpeg + libpng + libtiff are linked: OpenImageIO is loaded on demand for EXR/TIFF
# coefficient and float images (oiio_module.cpp dlopen()s oiio_bridge/), so `ptmkit --version`
# and the common commands start fast (docs/cli.md).
if(NOT PNG_FOUND)
  message(WARNING "ptmkit: libpng not found (Debian: libpng-dev): the ptmkit tool is not built")
  return()
endif()
file(GLOB PTMKIT_TOOL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(ptmkit ${PTMKIT_TOOL_SOURCES})
target_link_libraries(ptmkit PRIVATE ptmkit::core ptmkit_warnings Threads::Threads JPEG::JPEG ${CMAKE_DL_LIBS})
target_link_libraries(ptmkit PRIVATE PNG::PNG)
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

# Photos for `fit` / `lights` are decoded with their own libraries (image_load.cpp): TIFF too,
# so OpenImageIO stays off the start-up path.
find_package(TIFF QUIET)
if(TIFF_FOUND)
  target_link_libraries(ptmkit PRIVATE TIFF::TIFF)
  target_compile_definitions(ptmkit PRIVATE PTMKIT_HAVE_TIFF=1)
else()
  message(STATUS "ptmkit: libtiff not found: TIFF photos are read through OpenImageIO")
endif()

# Decoder tests (label cli): image_load with the codecs it links, outside the tool's main.
if(PTMKIT_BUILD_TESTS)
  find_package(GTest QUIET)
  if(GTest_FOUND)
    add_executable(test_ptmkit_image_load tests/test_image_load.cpp image_load.cpp image_save.cpp cli.cpp oiio_module.cpp)
    target_include_directories(test_ptmkit_image_load PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
    target_link_libraries(test_ptmkit_image_load PRIVATE GTest::gtest_main ptmkit::core ptmkit_warnings
                          Threads::Threads JPEG::JPEG PNG::PNG ${CMAKE_DL_LIBS})
    target_compile_definitions(test_ptmkit_image_load PRIVATE PTMKIT_BIN_TO_LIB="${_ptmkit_bin_to_lib}")
    if(TIFF_FOUND)
      target_link_libraries(test_ptmkit_image_load PRIVATE TIFF::TIFF)
      target_compile_definitions(test_ptmkit_image_load PRIVATE PTMKIT_HAVE_TIFF=1)
    endif()
    add_test(NAME ptmkit_image_load COMMAND test_ptmkit_image_load)
    set_tests_properties(ptmkit_image_load PROPERTIES LABELS cli)
    # Coefficient EXR/TIFF writers against their reader and `ptmkit info`.
    add_executable(test_ptmkit_coefficient_files tests/test_coefficient_files.cpp inputs.cpp image_save.cpp cli.cpp
                                                 oiio_module.cpp)
    target_include_directories(test_ptmkit_coefficient_files PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
    target_link_libraries(test_ptmkit_coefficient_files PRIVATE GTest::gtest_main ptmkit::core ptmkit_warnings
                          Threads::Threads PNG::PNG ${CMAKE_DL_LIBS})
    target_compile_definitions(test_ptmkit_coefficient_files PRIVATE PTMKIT_BIN_TO_LIB="${_ptmkit_bin_to_lib}"
                               PTMKIT_TOOL="$<TARGET_FILE:ptmkit>")
    add_dependencies(test_ptmkit_coefficient_files ptmkit)
    add_test(NAME ptmkit_coefficient_files COMMAND test_ptmkit_coefficient_files)
    set_tests_properties(ptmkit_coefficient_files PROPERTIES LABELS cli)
  endif()
endif()
