// SPDX-License-Identifier: Apache-2.0
#pragma once
// The fit's kernels (accumulate_kernels.cpp): the accumulation, the 8-pixel LRGB solve and the
// trimmed fit's normal equations, one table per SIMD level.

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
/// A trimmed fit's block (Fitter::addAll): photo i's samples of channel c at
/// samples[(i·channels + c)·kBlock + p], the packed AᵢᵀAᵢ of photo i at outer[21i..], its design
/// row at rows[6i..].
struct TrimmedBlock {
    const float* samples;
    int n, channels;
    const float* gains;
    float scale;  // samples · scale = the fitted values
    int trimDark, trimBright;
    const double* outer;
    const double* rows;
};
struct AccumulateKernels {
    AccumulateFn accumulateU8, accumulateU16, accumulateFloat;
    /// The same for the first three sums only (k < 3; w keeps 6 weights per photo), by sample type.
    struct {
        AccumulateFn u8, u16, f32;
    } accumulateThree;
    /// lrgbSolve<Floats8> (fit_detail.hpp): 8 pixels' LRGB from their per-channel fits.
    void (*lrgbSolve8)(const float* r, const float* meanRow, const Floats8 f[3][6], Floats8 out[9]);
    /// The normal equations of pixel p of a trimmed block without its trimDark darkest and
    /// trimBright brightest photos (luminance = Σ channels · gain, ties by index), summed in order
    /// of luminance: g = Σ AᵢᵀAᵢ (6×6, full), b[c] = Σ rowᵢ · sampleᵢ,c · scale · gainᵢ.
    /// keys: n values whose low 32 bits hold a permutation of 0..n−1 (start with 0, 1, …; each
    /// call leaves the pixel's order there, from which the next pixel's sorts fast).
    void (*trimmedNormalEquations)(const TrimmedBlock& block, int p, std::uint64_t* keys, double g[36], double b[3][6]);
};
PTMKIT_SIMD_TABLES(AccumulateKernels, kAccumulateKernels)

/// The table of the active level.
inline const AccumulateKernels& accumulateKernels() { return simd::select(kAccumulateKernelsLevels()); }

}  // namespace ptm::detail
