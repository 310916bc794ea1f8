#pragma once
// The fit's kernels (accumulate_kernels.cpp): the accumulation and the 8-pixel LRGB solve, one
// table per SIMD level.

#include <cstdint>

#include "simd/simd.hpp"

namespace ptm::detail {

inline constexpr int kBlock = 64;           // pixels per block of the all-images kernel (multiple of 8)
inline constexpr int kValues = 3 * kBlock;  // sample values (pixels × channels) per block

/// acc[k·kValues + j] = Σ_i w[6i + k]·src[i][j] for j < values ≤ kValues, k < 6: the 6 sums of
/// every sample value of a block over the n photos, src[i] the bytes of photo i's first sample
/// of the block (of the sample type the entry is named after).
using AccumulateFn = void (*)(const std::uint8_t* const* src, int n, const float* w, int values, float* acc);
/// 8 floats as a GCC/Clang vector (the fitter's v8), passed by pointer only.
typedef float Floats8 __attribute__((vector_size(32)));
struct AccumulateKernels {
    AccumulateFn accumulateU8, accumulateU16, accumulateFloat;
    /// lrgbSolve<Floats8> (fit_detail.hpp): 8 pixels' LRGB from their per-channel fits.
    void (*lrgbSolve8)(const float* r, const float* meanRow, const Floats8 f[3][6], Floats8 out[9]);
};
PTMKIT_SIMD_TABLES(AccumulateKernels, kAccumulateKernels)

/// The table of the active level.
inline const AccumulateKernels& accumulateKernels() { return simd::select(kAccumulateKernelsLevels()); }

}  // namespace ptm::detail
