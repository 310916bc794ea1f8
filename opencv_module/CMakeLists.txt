# OpenCV glue: the contrib-style module cv::ptm (opencv_module/ptm). Built when the top level
# found OpenCV (core, imgproc, imgcodecs); otherwise skipped with a message.
# Reset first, so a reconfigure without OpenCV does not keep exporting the module's dependency.
set(PTMKIT_EXPORTS_OPENCV OFF CACHE INTERNAL "ptmkitConfig.cmake must find OpenCV (opencv_ptm is exported)")
if(NOT OpenCV_FOUND)
  message(STATUS "ptmkit: OpenCV (core, imgproc, imgcodecs) not found, opencv_module/ skipped")
  return()
endif()
# The top level enables testing only after this folder is added; the module's tests need it here.
if(PTMKIT_BUILD_TESTS)
  enable_testing()
endif()
add_subdirectory(ptm)
