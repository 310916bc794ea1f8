// SPDX-License-Identifier: Apache-2.0
#pragma once
// The synthesis search's hot loops (search_kernels.cpp), one table per SIMD level: the FFT
// butterflies, the spectral bound's cross-spectrum products and the overlap distance's rows.
// Built without FMA contraction, so every level computes the same bounds and distances bit for
// bit: the search accepts the same candidates, and synthesis gives the same bytes, at every level.

#include <cstddef>
#include <cstdint>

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
    /// FftTile::transformBitReversed: fftTransform without its first step, fftBitReverse.
    void (*fftStages)(const FftPlan& plan, double* re, double* im, bool inverse);
    /// FftTile::bitReverse.
    void (*fftBitReverse)(const FftPlan& plan, double* re, double* im);
    /// FftTile::forwardPruned (`small` the m-point plan).
    void (*fftForwardPruned)(const FftPlan& plan, const double* inRe, const double* inIm, const FftPlan& small,
                             double* outRe, double* outIm, double* scratch, bool bitReversedOutput);
    /// z = conj(m)·e over n entries (split complex; e stored in float), or z += it with `accumulate`.
    void (*crossSpectrum)(const double* mr, const double* mi, const float* er, const float* ei, double* zr, double* zi,
                          std::size_t n, bool accumulate);
    /// lane[x mod kLanes] += (e[y·stride + x] − t[y·w + x])² for x < w, y < h, in double, row by
    /// row (overlapDistance's sum over one rectangle and channel).
    void (*squaredDifferences)(const float* e, std::size_t stride, const float* t, int w, int h, double* lane);
    /// The 2-D Hermitian part (Z(k) + conj(Z(−k))) / 2 of one frequency-row tile z, its mirror
    /// frequencies −k read from tile m (z itself for a self-mirrored tile): row r's mirror is
    /// mirrorRow[r] (n rows), lane l's is L − 1 − l, or (L − l) mod L with firstTile
    /// (SpectralIndex's tile layout: lane l of tile t is frequency t + l·tiles along y).
    void (*hermitianRows)(const double* zr, const double* zi, const double* mr, const double* mi, const int* mirrorRow,
                          int n, bool firstTile, double* hr, double* hi);
    /// The spectral bound's inverse transform along y takes two candidate-column tiles at once:
    /// re + i·im = H_a + i·H_b over k < n1, H the Hermitian part (Y(k) + conj(Y(−k))) / 2 of the
    /// column tiles at xa and xb (xb < 0: zero) of the half-transformed rows (row k at k·stride),
    /// element k at row order[k] (the transform's bit-reversal table; null: row k). Of the rows
    /// k with t = k mod rowTiles (SpectralIndex's row tiles) only those with 2t <= rowTiles are
    /// stored: with 0 < 2t < rowTiles, Y(−k) = conj(Y(k)) and H = Y(k); with 2t > rowTiles,
    /// H = conj(Y(−k)) (the same values as storing the conjugates and averaging).
    void (*hermitianPair)(const double* half, const double* halfIm, std::size_t stride, int n1, int rowTiles, int xa,
                          int xb, const int* order, double* re, double* im);
    /// The spectral bound's raw values of one candidate-column tile, y < rows, l < lanes:
    /// out[y·outStride + l] = t2 + e − 2·c − (margin + 4u·(t2 + |e| + 2·|c|)), c = cross[y·kFftLanes + l]·scale,
    /// e = energy[y·energyStride + l] (SpectralIndex::rawBounds).
    void (*rawValues)(const double* cross, int rows, int lanes, const double* energy, std::size_t energyStride,
                      double t2, double scale, double margin, double* out, std::size_t outStride);
    /// lowest[k] = min(lowest[k], bound[i]) over i < n, i ≡ k mod kSeedCandidates, skipping
    /// excluded[i] != 0 (excluded may be null): the fast search's seed cutoff.
    void (*residueMinima)(const double* bound, const std::uint8_t* excluded, std::int64_t n, double* lowest);
    /// The cascade's first pass over one candidate row: writes the x < n with !(bound[x]·factor >
    /// limit) and not excluded to alive (room for n), returns their count; `considered` gets the
    /// count of those not excluded.
    int (*firstPass)(const double* bound, const std::uint8_t* excluded, int n, double factor, double limit, int* alive,
                     int& considered);
    /// The x < n with bound[x] <= cutoff and not excluded (may be null), in order, to out (room
    /// for n); returns their count (the seed candidates' second pass).
    int (*atMost)(const double* bound, const std::uint8_t* excluded, int n, double cutoff, int* out);
};
PTMKIT_SIMD_TABLES(SearchKernels, kSearchKernels)

/// The table of the active level.
inline const SearchKernels& searchKernels() { return simd::select(kSearchKernelsLevels()); }

}  // namespace ptm::detail
