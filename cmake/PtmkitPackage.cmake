# SPDX-License-Identifier: Apache-2.0
# Installs a CMake package: find_package(ptmkit) gives ptmkit::core (and ptmkit::photo_io and
# ptmkit::opencv_ptm when built); each is a component with its own export set, so
# find_package(ptmkit COMPONENTS core) loads only the core and its dependencies (no OpenCV: how the
# OpenCV module finds an installed core inside OpenCV's own build).
# And a pkg-config file for the core (ptmkit.pc), for builds that do not use CMake.
include(CMakePackageConfigHelpers)
set(PTMKIT_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/ptmkit)
set(PTMKIT_PACKAGE_COMPONENTS core)
install(EXPORT ptmkitCoreTargets NAMESPACE ptmkit:: DESTINATION ${PTMKIT_CMAKE_DIR})
if(PTMKIT_EXPORTS_PHOTO_IO)
  list(APPEND PTMKIT_PACKAGE_COMPONENTS photo_io)
  install(EXPORT ptmkitPhotoIoTargets NAMESPACE ptmkit:: DESTINATION ${PTMKIT_CMAKE_DIR})
endif()
if(PTMKIT_EXPORTS_OPENCV)
  list(APPEND PTMKIT_PACKAGE_COMPONENTS opencv_ptm)
  install(EXPORT ptmkitOpenCVTargets NAMESPACE ptmkit:: DESTINATION ${PTMKIT_CMAKE_DIR})
endif()
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/ptmkitConfig.cmake.in
  ${PROJECT_BINARY_DIR}/ptmkitConfig.cmake INSTALL_DESTINATION ${PTMKIT_CMAKE_DIR})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/ptmkitConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/ptmkitConfig.cmake ${PROJECT_BINARY_DIR}/ptmkitConfigVersion.cmake
        DESTINATION ${PTMKIT_CMAKE_DIR})

# ptmkit.pc: paths relative to the .pc file's own location (pcfiledir), so the installed tree can be
# moved. A static core needs its dependencies on every link line; a shared one only when linking statically.
file(RELATIVE_PATH _ptmkit_pc_to_prefix "/${CMAKE_INSTALL_LIBDIR}/pkgconfig" "/")
string(REGEX REPLACE "/$" "" _ptmkit_pc_to_prefix "${_ptmkit_pc_to_prefix}")
set(PTMKIT_PC_PREFIX "\${pcfiledir}/${_ptmkit_pc_to_prefix}")
set(PTMKIT_PC_LIBDIR "\${prefix}/${CMAKE_INSTALL_LIBDIR}")
set(PTMKIT_PC_INCLUDEDIR "\${prefix}/${CMAKE_INSTALL_INCLUDEDIR}")
get_target_property(_ptmkit_core_type ptmkit_core TYPE)
if(_ptmkit_core_type STREQUAL "STATIC_LIBRARY")
  set(PTMKIT_PC_LIBS "-ljpeg -pthread")
  set(PTMKIT_PC_LIBS_PRIVATE "")
else()
  set(PTMKIT_PC_LIBS "")
  set(PTMKIT_PC_LIBS_PRIVATE "-ljpeg -pthread")
endif()
configure_file(${PROJECT_SOURCE_DIR}/cmake/ptmkit.pc.in ${PROJECT_BINARY_DIR}/ptmkit.pc @ONLY)
install(FILES ${PROJECT_BINARY_DIR}/ptmkit.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
