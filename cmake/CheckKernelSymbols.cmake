# SPDX-License-Identifier: Apache-2.0
# ctest -R simd.kernel_symbols: the objects of a kernel source compiled for LEVEL may define
# weak (mergeable) symbols only inside namespace ptm::detail::LEVEL (or its headers' inline
# namespace ptm::detail::per_level_LEVEL). Anything else (an inline
# function of a shared header, a library template instantiated there) could be picked by the
# linker for baseline code too, with the level's instructions in it.
#   cmake -DNM=nm -DLEVEL=avx2 "-DOBJECTS=a.o|b.o" -P CheckKernelSymbols.cmake
string(REPLACE "|" ";" objects "${OBJECTS}")
set(bad "")
foreach(obj ${objects})
  execute_process(COMMAND ${NM} -C --defined-only "${obj}" OUTPUT_VARIABLE out RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${NM} failed on ${obj}")
  endif()
  string(REPLACE "\n" ";" lines "${out}")
  foreach(line ${lines})
    # (DW.ref.__gxx_personality_v0: the exception-handling personality pointer, data.)
    if(line MATCHES "^[0-9a-f]* [WVu] (.*)$" AND NOT CMAKE_MATCH_1 MATCHES "ptm::detail::(per_level_)?${LEVEL}::|^DW\\.ref\\.")
      string(APPEND bad "\n  ${obj}: ${CMAKE_MATCH_1}")
    endif()
  endforeach()
endforeach()
if(bad)
  message(FATAL_ERROR "weak symbols outside ptm::detail::${LEVEL} in the ${LEVEL} kernels:${bad}")
endif()
message(STATUS "${LEVEL} kernels: no weak symbol outside ptm::detail::${LEVEL}")
