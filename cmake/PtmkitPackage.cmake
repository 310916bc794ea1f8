# Installs a CMake package: find_package(ptmkit) gives ptmkit::core (and ptmkit::opencv_ptm when built).
include(CMakePackageConfigHelpers)
set(PTMKIT_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/ptmkit)
install(EXPORT ptmkitTargets NAMESPACE ptmkit:: DESTINATION ${PTMKIT_CMAKE_DIR})
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/ptmkitConfig.cmake.in
  ${PROJECT_BINARY_DIR}/ptmkitConfig.cmake INSTALL_DESTINATION ${PTMKIT_CMAKE_DIR})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/ptmkitConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/ptmkitConfig.cmake ${PROJECT_BINARY_DIR}/ptmkitConfigVersion.cmake
        DESTINATION ${PTMKIT_CMAKE_DIR})
