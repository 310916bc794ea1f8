# SPDX-License-Identifier: Apache-2.0
# Installs only the Python component of the build into PREFIX, then imports ptmkit from
# PREFIX/SUBDIR alone (-I: no user site, no PYTHONPATH from the environment) and relights with it.
file(REMOVE_RECURSE ${PREFIX})
execute_process(COMMAND ${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${PREFIX} --component python
                RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "cmake --install failed (${rc})")
endif()
if(IS_ABSOLUTE "${SUBDIR}")
  set(dir ${SUBDIR})
else()
  set(dir ${PREFIX}/${SUBDIR})
endif()
execute_process(
  COMMAND ${PYTHON} -I -c "import sys; sys.path.insert(0, sys.argv[1]); import numpy, ptmkit
assert ptmkit.__file__.startswith(sys.argv[1]), ptmkit.__file__
img = ptmkit.relight(numpy.full((4, 5, 9), 0.5, numpy.float32), (0, 0, 1))
assert img.shape == (4, 5, 3) and img.dtype == numpy.uint8, (img.shape, img.dtype)
print('imported', ptmkit.__file__)" ${dir}
  RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "import ptmkit from ${dir} failed (${rc})")
endif()
