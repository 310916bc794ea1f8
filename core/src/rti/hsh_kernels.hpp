// SPDX-License-Identifier: Apache-2.0
#pragma once
// The HSH fitter's hot loops (hsh_kernels.cpp), one table per SIMD level: solving a run of pixels
// from their 16-bit sums, putting eight pixels' coefficients on the file's byte grid (hsh_fit.cpp,
// Impl::quantise), both fused over a run for the write pass, the range pass's tail test and the
// sums' rounding to steps. Double lanes without FMA contraction, each lane the same arithmetic as
// the scalar code, so every level writes the same bytes and sums the same errors.

#include <cstddef>
#include <cstdint>

#include "simd/simd.hpp"

namespace ptm::detail {

/// A term grid and the normal matrix the pixels share.
struct HshGrid {
    int terms;              ///< 4 or 9
    const double* gram;     ///< terms × terms, row-major: AᵀA
    const double* bias;     ///< per term
    const double* perUnit;  ///< per term: 255 / scale, 0 for an empty range
    /// Per term, as floats: byte k decodes to double(float(k) / 255 · scale + bias), as the
    /// reader computes it (in lanes here, not looked up).
    const float* scale;
    const float* floatBias;
};

/// One band of a run of pixels of a fit whose sums are 16-bit whitened values (hsh_fit.cpp,
/// Impl::packed) and whose normal matrix is shared.
struct HshSolveRun {
    int terms;                          ///< 4 or 9
    int count;                          ///< pixels, at most kHshRun
    const std::int16_t* const* planes;  ///< per term: the band's plane at the run's first pixel
    double unit;                        ///< the value of one step
    const double* cholesky;             ///< terms × terms, row-major: L (AᵀA = L·Lᵀ)
    const double* inverse;              ///< terms × terms: the ridge fit's M (read as MatK::applyFixed)
    double* b;                          ///< out: b of pixel q at b + q·stride (terms values), unless null
    double* c;                          ///< out: coefficients of pixel q at c + q·stride
    std::size_t bStride, cStride;       ///< in doubles
    /// Unless null: adds Σ_q u_i·u_j (u the run's steps) to stepMoments[i·terms + j], i ≤ j,
    /// exactly (whole numbers; the caller keeps the sums below 2⁵³).
    double* stepMoments;
};
inline constexpr int kHshRun = 64;
/// Pixels quantised per call (HshKernels::quantiseLanes).
inline constexpr int kHshQuantiseLanes = 8;

/// A whitened sum to the nearest step of the 16-bit form (hsh_fit.cpp, Impl::packed): clamped
/// to ±32767, halves away from zero.
inline std::int16_t toStep(float v) {
    v = v < -32767.0f ? -32767.0f : v > 32767.0f ? 32767.0f : v;
    return std::int16_t(v + __builtin_copysignf(0.5f, v));
}

struct HshKernels {
    /// b = L·u and c = M·b for the run, plane by plane across its pixels: the products summed in
    /// the order the fitter's scalar code sums them, so the same values at every level.
    void (*solveRun)(const HshSolveRun& run);
    /// For q < kHshQuantiseLanes: pixel q's bytes (3 bands × terms, band-major; to bytes[q] unless null) for its
    /// coefficients c[q], each rounded to its nearest grid step and then moved by at most one step
    /// where that lowers cᵀGc − 2cᵀb (b[q]: its Aᵀ·I), in up to 2 sweeps; errors[q] = that sum.
    void (*quantiseLanes)(const HshGrid& grid, const double* const* b, const double* const* c,
                          std::uint8_t* const* bytes, double* errors);
    /// One band of a run solved as solveRun solves it (run.b and run.c unused) and quantised as
    /// quantiseLanes quantises, the pixel's bytes at bytes + q·byteStride (band·terms + t), its
    /// error added to errors[q]; errors holds kHshRun values (beyond count: scratch).
    void (*solveQuantiseRun)(const HshSolveRun& run, const HshGrid& grid, int band, std::uint8_t* bytes,
                             std::size_t byteStride, double* errors);
    /// out[q] = toStep(in[q·stride]) for q < count (stride 1 and 3 run as vector loops).
    void (*toSteps)(const float* in, int stride, int count, std::int16_t* out);
    /// Whether some float(values[k]), k < count, is < below[k], > above[k] or NaN; adds to
    /// atLow[k] and atHigh[k] whether it equals below[k] and above[k].
    bool (*tailTest)(const double* values, const float* below, const float* above, std::size_t count,
                     std::uint32_t* atLow, std::uint32_t* atHigh);
    /// One band of a run solved as solveRun solves it (run.b and run.c unused), its coefficients
    /// planar at c (term t's at c + t·kHshRun), and tested as tailTest tests them against
    /// below[t] and above[t] (counts per term): bit q of the result is set if pixel q has a value
    /// beyond.
    std::uint64_t (*solveTailsRun)(const HshSolveRun& run, const float* below, const float* above, std::uint32_t* atLow,
                                   std::uint32_t* atHigh, double* c);
};
PTMKIT_SIMD_TABLES(HshKernels, kHshKernels)

/// The table of the active level.
inline const HshKernels& hshKernels() { return simd::select(kHshKernelsLevels()); }

}  // namespace ptm::detail
