#pragma once
// The synthesis search's hot loops (search_kernels.cpp), one table per SIMD level: the FFT
// butterflies, the spectral bound's cross-spectrum products and the overlap distance's rows.
// Built without FMA contraction, so every level computes the same bounds and distances bit for
// bit: the search accepts the same candidates, and synthesis gives the same bytes, at every level.

#include <cstddef>

#include "simd/simd.hpp"

namespace ptm::detail {

/// What an FftTile's kernels read: its length and tables (fft.hpp).
struct FftPlan {
    int n;
    const int* bitReversed;
    const double* cos;  ///< exp(−2πi·k/n) = cos[k] + i·sin[k], k < n/2
    const double* sin;
};

struct SearchKernels {
    /// FftTile::transform.
    void (*fftTransform)(const FftPlan& plan, double* re, double* im, bool inverse);
    /// FftTile::forwardPruned (`small` the m-point plan).
    void (*fftForwardPruned)(const FftPlan& plan, const double* inRe, const double* inIm, const FftPlan& small,
                             double* outRe, double* outIm, double* scratch);
    /// z = conj(m)·e over n entries (split complex; e stored in float), or z += it with `accumulate`.
    void (*crossSpectrum)(const double* mr, const double* mi, const float* er, const float* ei, double* zr, double* zi,
                          std::size_t n, bool accumulate);
    /// lane[x mod kLanes] += (e[y·stride + x] − t[y·w + x])² for x < w, y < h, in double, row by
    /// row (overlapDistance's sum over one rectangle and channel).
    void (*squaredDifferences)(const float* e, std::size_t stride, const float* t, int w, int h, double* lane);
};
PTMKIT_SIMD_TABLES(SearchKernels, kSearchKernels)

/// The table of the active level.
inline const SearchKernels& searchKernels() { return simd::select(kSearchKernelsLevels()); }

}  // namespace ptm::detail
