// SPDX-License-Identifier: Apache-2.0
#pragma once
// The spectral lower bound of the fast search: the exact overlap distance restricted to the
// example's few principal feature channels, for every candidate at once by FFT correlation.
//
// Q = the eigenvectors of the example's channel covariance (orthonormal), k = the leading ones
// carrying kSpectralEnergy of the variance, μ = the channel means. For target t and candidate e
// over the overlap mask (t' = Qᵀ(t − μ), e' = Qᵀ(e − μ): centring keeps the values small),
//     d(t, e) = Σ_q ‖t(q) − e(q)‖² = Σ_q ‖Qᵀ(t(q) − e(q))‖² >= Σ_{j<k} Σ_q (t' − e')_j²
//             = T2 + E2(candidate) − 2·X(candidate),
// T2 the target's energy in those channels, E2 the candidate's (double prefix sums), X their
// cross-correlation: channel pairs packed as complex planes, one 2-D FFT per pair and query,
// one inverse FFT per query (the real part of IFFT(Σ conj(M_p)·E_p) sums the pairs'
// correlations). Every rounding error (rotation, prefix sums, FFT by Higham's bound, the final
// sum, the example spectra's storage in float) is bounded and subtracted, so the bound never
// exceeds the true distance.

#include <cstdint>
#include <memory>
#include <mutex>
#include <utility>
#include <vector>

#include "model/plane_memory.hpp"
#include "ptm/basis.hpp"
#include "ptm/exec.hpp"
#include "search/fft.hpp"

namespace ptm::detail {

struct Rect;

/// Fraction of the example's feature variance the bound's channels must carry.
constexpr double kSpectralEnergy = 0.97;
/// Channel pairs correlated by FFT for every candidate; the bound's further channels are added
/// directly, only for the candidates the FFT part leaves (about 0.5% of them). On the tablet (6
/// channels) a third FFT pair cost more than the direct sums: its transforms are per candidate,
/// the direct sums only per survivor.
constexpr int kFftPairs = 2;

/// What SpectralIndex::rawBounds leaves for SpectralIndex::refine (valid until the same thread's
/// next rawBounds call).
struct SpectralQuery {
    double shift = 0;                      ///< see SpectralIndex::bound
    const double* directTarget = nullptr;  ///< the rotated target's direct channels, block x block each
};
/// Largest padded FFT area (points) the index is built for; beyond it the search uses box bounds.
constexpr std::int64_t kSpectralMaxPoints = std::int64_t(1) << 22;
/// Memory budget of the example's spectra, counted at 16 bytes per point and channel pair (they
/// are stored in float now, and only for the FFT pairs, so the budget is conservative): above it
/// the bound uses fewer channels.
constexpr std::int64_t kSpectralMaxBytes = std::int64_t(1) << 28;
/// Candidate energies kept per index (SpectralIndex::candidateEnergy): at most this many overlap
/// layouts (an output's blocks have a handful: first row, first column, the rest, the wrapped
/// edges) and this many bytes, though always the latest one.
constexpr std::size_t kEnergyCacheLayouts = 8;
constexpr std::size_t kEnergyCacheBytes = std::size_t(1) << 26;

class SpectralIndex {
public:
    /// `image` as in SearchSource; candidates are the top-left corners of block x block blocks.
    SpectralIndex(const FeatureImage& image, int block, const Exec& exec);
    /// Whether an index for this image fits kSpectralMaxPoints.
    static bool fits(int width, int height);

    int channelsUsed() const { return used_; }
    /// Whether some of the bound's channels are added by refine() rather than by FFT.
    bool refines() const { return used_ > fftUsed_; }

    /// Raw bound values of every candidate for the query (rects: disjoint, inside the block;
    /// target[r][channel * area + row * w + col]): out[cy * candidatesX + cx]. Returns the
    /// query's shift: bound(raw, shift) is then a lower bound of the candidate's distance, and
    /// increases with raw (so raw values order candidates like their bounds). Without refine()
    /// the raw values cover the FFT channels only (a weaker bound, still valid).
    SpectralQuery rawBounds(const std::vector<Rect>& rects, const std::vector<std::vector<float>>& target,
                            const Exec& exec, double* out) const;
    /// A candidate's raw value with the direct channels added (>= raw, still a raw value for
    /// bound() with the same shift): their exact rotated distance, less its rounding.
    double refine(const SpectralQuery& query, const std::vector<Rect>& rects, double raw, int cx, int cy) const;
    double bound(double raw, double shift) const;
    /// A raw value above this has bound(raw, shift) > threshold.
    double rejectionLimit(double threshold, double shift) const;

private:
    int width_, height_, channels_, block_, n1_, n2_, used_, pairs_;
    int fftPairs_ = 0, fftUsed_ = 0;  // the pairs (channels) correlated by FFT: the first ones
    int candidatesX_, candidatesY_;
    FftTile rowsFft_, colsFft_;        // lengths n1 (along y) and n2 (along x)
    FftTile blockFft_;                 // length bit_ceil(block): the query's pruned transform along x
    std::vector<FftTile> columnFfts_;  // lengths 1, 2, 4, ... below n1 and up to bit_ceil(block)
    std::vector<int> mirrorRow_;       // row of frequency −k2 in a tile stored at rev(k2)
    /// The pruned transform along y for columns whose first `rows` rows may be non-zero, or null
    /// (the full transform) when none is shorter than n1.
    const FftTile* prunedFft(int rows) const;
    std::vector<double> mean_;      // the example's channel means: values are rotated centred
    std::vector<double> rotation_;  // rotation_[c * used_ + j] = Q(c, j)
    double rotationDefect_ = 0;     // ‖QᵀQ − I‖_F over the used columns: σ_max(Q)² <= 1 + it
    double rotationError_ = 0;      // largest rounding error of one rotated example value
    // Per pair: [k1 tile][rev(k2)][lane] re, then im (lane l of tile t is k1 = t + l·n1/L; k2 bit-reversed, as
    // forwardRowsTile leaves the query's spectra: the inverse along x then skips its permutation). Stored in float:
    // every query streams all of it, and the rounding adds only u_float·‖M‖·‖E‖ to the cross-correlation (in the
    // bound's margin).
    std::vector<float, PlaneAllocator<float>> spectrum_;
    std::vector<double> pairNorm1_, pairNorm2_;           // per pair: ‖e_p‖₁ and ‖e_p‖₂ of the packed plane
    std::vector<double, PlaneAllocator<double>> direct_;  // the rotated example's channels fftUsed_ .. used_
    std::vector<double, PlaneAllocator<double>>
        energyPrefix_;        // prefix sums of Σ_{j<fftUsed} (Qᵀe)_j², stride prefixStride()
    double energyGuard_ = 0;  // bound on the rounding error of one box sum of energy
    /// Every candidate's Σ over `rects` of its box sums of energyPrefix_ ([y][x], x < whole tiles):
    /// it depends on the overlap's layout only, which repeats from block to block, so it is summed
    /// once per layout and cached (thread-safe; the same values as summing it per query).
    std::shared_ptr<const std::vector<double>> candidateEnergy(const std::vector<Rect>& rects, const Exec& exec) const;
    mutable std::mutex energyMutex_;
    mutable std::vector<std::pair<std::vector<int>, std::shared_ptr<const std::vector<double>>>>
        energyCache_;  // (x, y, w, h per rect, energies)

    std::int64_t prefixStride() const { return width_ + 1 + kFftLanes; }  // padded for whole tiles
    std::size_t pairSize() const { return std::size_t(2) * std::size_t(n1_) * std::size_t(n2_); }
};

}  // namespace ptm::detail
