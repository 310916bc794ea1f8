# SPDX-License-Identifier: Apache-2.0
# cmake -P script behind the install_consumer test (arguments: see CMakeLists.txt).
function(run step)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${step} failed (${rc}):\n${out}\n${err}")
  endif()
  message(STATUS "${step}: ok")
endfunction()

file(REMOVE_RECURSE ${PREFIX} ${CONSUMER_BUILD} ${CONSUMER_BUILD}-core)
set(config_args)
if(CONFIG)
  set(config_args --config ${CONFIG})
endif()
run("install into ${PREFIX}" ${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${PREFIX} ${config_args})
run("configure consumer" ${CMAKE_COMMAND} -S ${CONSUMER_SOURCE} -B ${CONSUMER_BUILD} -G ${GENERATOR}
    -DCMAKE_CXX_COMPILER=${CXX_COMPILER} -DCMAKE_PREFIX_PATH=${PREFIX} -DCMAKE_BUILD_TYPE=Release
    -DCONSUMER_WITH_OPENCV=${WITH_OPENCV} -DCONSUMER_WITH_PHOTO_IO=${WITH_PHOTO_IO})
run("build consumer" ${CMAKE_COMMAND} --build ${CONSUMER_BUILD} ${config_args})
find_program(consumer NAMES ptmkit_consumer PATHS ${CONSUMER_BUILD} ${CONSUMER_BUILD}/Release NO_DEFAULT_PATH)
if(NOT consumer)
  message(FATAL_ERROR "ptmkit_consumer was not built in ${CONSUMER_BUILD}")
endif()
run("run consumer" ${consumer})

# The core component alone, with OpenCV and libpng made unfindable: the package must not need them.
run("configure core-only consumer" ${CMAKE_COMMAND} -S ${CONSUMER_SOURCE} -B ${CONSUMER_BUILD}-core -G ${GENERATOR}
    -DCMAKE_CXX_COMPILER=${CXX_COMPILER} -DCMAKE_PREFIX_PATH=${PREFIX} -DCMAKE_BUILD_TYPE=Release
    -DCONSUMER_COMPONENTS=core -DCMAKE_DISABLE_FIND_PACKAGE_OpenCV=ON -DCMAKE_DISABLE_FIND_PACKAGE_PNG=ON)
run("build core-only consumer" ${CMAKE_COMMAND} --build ${CONSUMER_BUILD}-core ${config_args})

# The pkg-config file: a build without CMake compiles and links the same consumer from its flags alone.
find_program(PKG_CONFIG_EXECUTABLE pkg-config)
if(NOT PKG_CONFIG_EXECUTABLE)
  message(STATUS "pkg-config not found: ptmkit.pc not checked")
  return()
endif()
set(ENV{PKG_CONFIG_PATH} ${PREFIX}/${LIBDIR}/pkgconfig)
execute_process(COMMAND ${PKG_CONFIG_EXECUTABLE} --cflags --libs ptmkit RESULT_VARIABLE rc
                OUTPUT_VARIABLE pc_flags ERROR_VARIABLE pc_err OUTPUT_STRIP_TRAILING_WHITESPACE)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "pkg-config --cflags --libs ptmkit failed:\n${pc_err}")
endif()
message(STATUS "pkg-config --cflags --libs ptmkit: ${pc_flags}")
separate_arguments(pc_flags UNIX_COMMAND "${pc_flags}")
run("build consumer with pkg-config flags" ${CXX_COMPILER} -std=c++20 ${CONSUMER_SOURCE}/main.cpp
    -DPTMKIT_EXPECTED_VERSION="${VERSION}" ${pc_flags} -o ${CONSUMER_BUILD}/ptmkit_pc_consumer)
run("run pkg-config consumer" ${CONSUMER_BUILD}/ptmkit_pc_consumer)
