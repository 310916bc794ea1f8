# SPDX-License-Identifier: Apache-2.0
# Run-time SIMD dispatch (core/src/simd/simd.hpp): the levels this build compiles its kernel
# sources (*_kernels.cpp) for, and the flags of each. x86-64: scalar (the baseline), sse4
# (x86-64-v2), avx2 (x86-64-v3: AVX2 + FMA), avx512 (x86-64-v4 + AVX512_VBMI, which the relight
# byte interleave uses); simd.cpp checks every one of these features with cpuid/xgetbv before
# choosing a level. Other architectures compile the scalar level only.
include(CheckCXXCompilerFlag)
set(PTMKIT_SIMD_LEVELS scalar)
set(PTMKIT_SIMD_FLAGS_scalar "")
if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|amd64)$")
  check_cxx_compiler_flag("-march=x86-64-v4 -mavx512vbmi" PTMKIT_HAVE_X86_LEVELS)
  if(PTMKIT_HAVE_X86_LEVELS)
    list(APPEND PTMKIT_SIMD_LEVELS sse4 avx2 avx512)
    set(PTMKIT_SIMD_FLAGS_sse4 -march=x86-64-v2)
    set(PTMKIT_SIMD_FLAGS_avx2 -march=x86-64-v3)
    set(PTMKIT_SIMD_FLAGS_avx512 -march=x86-64-v4 -mavx512vbmi)
  endif()
endif()

# Compiles `sources` once per level into object libraries added to `target`, each with
# PTMKIT_SIMD_NS=<level> and the level's flags after the target's own (so they win over
# -march=native too), sharing the target's include paths and libraries' usage requirements.
function(ptmkit_add_simd_kernels target)
  set(sources ${ARGN})
  foreach(level ${PTMKIT_SIMD_LEVELS})
    set(lib ${target}_kernels_${level})
    add_library(${lib} OBJECT ${sources})
    target_compile_features(${lib} PRIVATE cxx_std_20)
    target_include_directories(${lib} PRIVATE $<TARGET_PROPERTY:${target},INCLUDE_DIRECTORIES>)
    target_compile_definitions(${lib} PRIVATE PTMKIT_SIMD_NS=${level}
                               $<TARGET_PROPERTY:${target},COMPILE_DEFINITIONS>)
    target_link_libraries(${lib} PRIVATE Eigen3::Eigen ptmkit_warnings)  # not ptmkit_arch: the level decides
    # Optimised in Debug builds too: at -O0 the inline functions of shared headers (planeCount,
    # std::min, std::array's operator[]) would be emitted here, built for this level.
    target_compile_options(${lib} PRIVATE ${PTMKIT_SIMD_FLAGS_${level}} $<$<CONFIG:Debug>:-O2>)
    set_target_properties(${lib} PROPERTIES POSITION_INDEPENDENT_CODE ON)
    target_sources(${target} PRIVATE $<TARGET_OBJECTS:${lib}>)
  endforeach()
  if(PTMKIT_HAVE_X86_LEVELS)
    target_compile_definitions(${target} PRIVATE PTMKIT_SIMD_X86)
    foreach(level ${PTMKIT_SIMD_LEVELS})
      target_compile_definitions(${target}_kernels_${level} PRIVATE PTMKIT_SIMD_X86)
    endforeach()
  endif()
endfunction()
