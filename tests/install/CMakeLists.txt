# SPDX-License-Identifier: Apache-2.0
# Installs the build into a temporary prefix, then configures, builds and runs a small consumer
# project that uses find_package(ptmkit) — ptmkit::core, and ptmkit::photo_io and ptmkit::opencv_ptm
# when they are part of this build; then the same program built from `pkg-config --cflags --libs ptmkit`. It checks what users get from `cmake --install`, not the build tree.
set(prefix ${CMAKE_CURRENT_BINARY_DIR}/prefix)
set(consumer_build ${CMAKE_CURRENT_BINARY_DIR}/consumer-build)
if(TARGET opencv_ptm)
  set(with_opencv ON)
else()
  set(with_opencv OFF)
endif()
if(TARGET ptmkit_photo_io)
  set(with_photo_io ON)
else()
  set(with_photo_io OFF)
endif()
add_test(NAME install_consumer
  COMMAND ${CMAKE_COMMAND}
    -DBUILD_DIR=${PROJECT_BINARY_DIR} -DPREFIX=${prefix} -DCONSUMER_SOURCE=${CMAKE_CURRENT_SOURCE_DIR}/consumer
    -DCONSUMER_BUILD=${consumer_build} -DWITH_OPENCV=${with_opencv} -DWITH_PHOTO_IO=${with_photo_io} -DCONFIG=$<CONFIG>
    -DGENERATOR=${CMAKE_GENERATOR} -DCXX_COMPILER=${CMAKE_CXX_COMPILER}
    -DLIBDIR=${CMAKE_INSTALL_LIBDIR} -DVERSION=${PROJECT_VERSION}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/run_install_test.cmake)
# Configures and builds a project (~15 s); it needs the whole build done.
set_tests_properties(install_consumer PROPERTIES LABELS install TIMEOUT 300)
