# SPDX-License-Identifier: Apache-2.0
# The core library: everything that knows what a PTM is. Depends on Eigen3 and libjpeg only.
file(GLOB_RECURSE PTMKIT_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
# Kernel sources are compiled once per SIMD level instead (cmake/PtmkitSimd.cmake).
file(GLOB_RECURSE PTMKIT_KERNEL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*_kernels.cpp)
list(REMOVE_ITEM PTMKIT_CORE_SOURCES ${PTMKIT_KERNEL_SOURCES})
add_library(ptmkit_core ${PTMKIT_CORE_SOURCES})
add_library(ptmkit::core ALIAS ptmkit_core)
# Relighting gives the same bytes on every machine and in every path (vector, scalar, reference):
# no FMA contraction in its sources (the default loop is memory bound: FMA would gain little).
file(GLOB PTMKIT_RELIGHT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/relight/*.cpp)
list(APPEND PTMKIT_RELIGHT_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/src/rti/rti_relight.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/src/reflectance/reflectance.cpp)
set_source_files_properties(${PTMKIT_RELIGHT_SOURCES} PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
# The fitter's 8-float vector helpers are internal and inlined: no vector crosses an ABI
# boundary, so GCC's note that returning one changes the ABI without AVX (builds without
# -march, e.g. the sanitizer preset) does not apply. A pragma cannot silence it (emitted late).
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/src/fit/fitter.cpp PROPERTIES COMPILE_OPTIONS -Wno-psabi)
# The fit's accumulation, like relighting, rounds alike at every level (no FMA contraction).
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/src/fit/accumulate_kernels.cpp PROPERTIES COMPILE_OPTIONS
                            "-ffp-contract=off;-Wno-psabi")
# So do synthesis's search and composition: the same bounds and distances (so the same
# candidates) and the same blended values at every level.
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/src/search/search_kernels.cpp PROPERTIES COMPILE_OPTIONS
                            "-ffp-contract=off;-Wno-psabi")
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/src/synth/compose_kernels.cpp PROPERTIES COMPILE_OPTIONS
                            -ffp-contract=off)
# And the writers' passes: the same bytes and error sums, so the same scales and biases, at every level.
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/src/format/quantise_kernels.cpp PROPERTIES COMPILE_OPTIONS
                            "-ffp-contract=off;-Wno-psabi")
# The HSH fitter's quantisation: the same bytes at every level.
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/src/rti/hsh_kernels.cpp PROPERTIES COMPILE_OPTIONS
                            "-ffp-contract=off;-Wno-psabi")
set_target_properties(ptmkit_core PROPERTIES EXPORT_NAME core OUTPUT_NAME ptmkit_core)
# ptm/version.hpp is generated from the project version, beside the other public headers once installed.
set(PTMKIT_GENERATED_INCLUDE_DIR ${CMAKE_CURRENT_BINARY_DIR}/generated/include)
configure_file(${PROJECT_SOURCE_DIR}/cmake/version.hpp.in ${PTMKIT_GENERATED_INCLUDE_DIR}/ptm/version.hpp @ONLY)
target_include_directories(ptmkit_core
  PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<BUILD_INTERFACE:${PTMKIT_GENERATED_INCLUDE_DIR}>
         $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_compile_features(ptmkit_core PUBLIC cxx_std_20)
target_link_libraries(ptmkit_core PRIVATE $<BUILD_INTERFACE:Eigen3::Eigen> JPEG::JPEG Threads::Threads
                      $<BUILD_INTERFACE:ptmkit_warnings> $<BUILD_INTERFACE:ptmkit_arch>)
ptmkit_add_simd_kernels(ptmkit_core ${PTMKIT_KERNEL_SOURCES})
# The package component "core" (cmake/PtmkitPackage.cmake): its own export set, so
# find_package(ptmkit COMPONENTS core) loads no other part's dependencies.
if(NOT PTMKIT_CORE_ONLY)
  install(TARGETS ptmkit_core EXPORT ptmkitCoreTargets
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
  install(DIRECTORY include/ptm DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  install(FILES ${PTMKIT_GENERATED_INCLUDE_DIR}/ptm/version.hpp DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/ptm)
endif()
