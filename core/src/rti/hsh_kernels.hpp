// SPDX-License-Identifier: Apache-2.0
#pragma once
// The HSH fitter's hot loop (hsh_kernels.cpp), one table per SIMD level: putting four pixels'
// coefficients on the file's byte grid (hsh_fit.cpp, Impl::quantise). Double lanes without FMA
// contraction, each lane the same arithmetic as the scalar quantise, so every level writes the
// same bytes and sums the same errors.

#include <cstdint>

#include "simd/simd.hpp"

namespace ptm::detail {

/// A term grid and the normal matrix the four pixels share.
struct HshGrid {
    int terms;              ///< 4 or 9
    const double* gram;     ///< terms × terms, row-major: AᵀA
    const double* value;    ///< terms × 256: each byte's value as the reader decodes it
    const double* bias;     ///< per term
    const double* perUnit;  ///< per term: 255 / scale, 0 for an empty range
};

struct HshKernels {
    /// For q < 4: pixel q's bytes (3 bands × terms, band-major; to bytes[q] unless null) for its
    /// coefficients c[q], each rounded to its nearest grid step and then moved by at most one step
    /// where that lowers cᵀGc − 2cᵀb (b[q]: its Aᵀ·I), in up to 4 sweeps; errors[q] = that sum.
    void (*quantise4)(const HshGrid& grid, const double* const* b, const double* const* c, std::uint8_t* const* bytes,
                      double* errors);
};
PTMKIT_SIMD_TABLES(HshKernels, kHshKernels)

/// The table of the active level.
inline const HshKernels& hshKernels() { return simd::select(kHshKernelsLevels()); }

}  // namespace ptm::detail
