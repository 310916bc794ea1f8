# SPDX-License-Identifier: Apache-2.0
# ptmkit::photo_io: photos decoded for fitting (JPEG, PNG, TIFF, PGM/PPM, PFM), EXIF orientation,
# capture-folder listing. One source file per codec (src/<codec>.cpp), libvips-style. Depends on the
# core, libjpeg, libpng and (when found) libtiff; never on OpenCV or OpenImageIO: applications add
# other formats through setFallbackOpener (the ptmkit tool's OpenImageIO hook, tools/ptmkit/image_load.cpp).
if(NOT PNG_FOUND)
  message(WARNING "photo_io: libpng not found (Debian: libpng-dev): ptmkit::photo_io and the ptmkit tool are not built")
  return()
endif()
find_package(TIFF QUIET)
file(GLOB PTMKIT_PHOTO_IO_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(ptmkit_photo_io ${PTMKIT_PHOTO_IO_SOURCES})
add_library(ptmkit::photo_io ALIAS ptmkit_photo_io)
set_target_properties(ptmkit_photo_io PROPERTIES EXPORT_NAME photo_io OUTPUT_NAME ptmkit_photo_io)
target_include_directories(ptmkit_photo_io
  PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(ptmkit_photo_io PUBLIC ptmkit::core PRIVATE JPEG::JPEG PNG::PNG $<BUILD_INTERFACE:ptmkit_warnings>)
set(PTMKIT_PHOTO_IO_TIFF OFF)
if(TIFF_FOUND)
  target_link_libraries(ptmkit_photo_io PRIVATE TIFF::TIFF)
  target_compile_definitions(ptmkit_photo_io PRIVATE PTMKIT_HAVE_TIFF=1)
  set(PTMKIT_PHOTO_IO_TIFF ON)
else()
  message(STATUS "photo_io: libtiff not found: TIFF photos go to the fallback opener")
endif()
# ptmkitConfig.cmake finds what a static photo_io links against.
set(PTMKIT_EXPORTS_PHOTO_IO ON CACHE INTERNAL "ptmkit::photo_io is exported")
set(PTMKIT_EXPORTS_PHOTO_IO_TIFF ${PTMKIT_PHOTO_IO_TIFF} CACHE INTERNAL "ptmkit::photo_io links libtiff")
install(TARGETS ptmkit_photo_io EXPORT ptmkitPhotoIoTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ptm DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
