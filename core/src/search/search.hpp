// SPDX-License-Identifier: Apache-2.0
#pragma once
// Candidate search for block quilting: given what is already placed over a block's overlap,
// find every example position whose overlap error is within the acceptance threshold.
//
// Both searches return the same set: brute force measures every candidate; the fast search
// rejects candidates by a lower bound of their distance and measures the survivors with the
// very same distance function. Two bounds: the spectral one (spectral.hpp: the exact distance
// over the example's principal channels, by FFT correlation; the default) and hierarchical
// box sums (Cauchy-Schwarz: over a box of n values, Σ(x−y)² >= (Σx − Σy)² / n; splitting a box
// only raises the bound) from double prefix sums, for examples too large for the FFT grid.

#include <algorithm>
#include <cstdint>
#include <limits>
#include <memory>
#include <vector>

#include "model/plane_memory.hpp"
#include "ptm/basis.hpp"
#include "ptm/exec.hpp"
#include "search/spectral.hpp"

namespace ptm::detail {

/// A rectangle in block-local coordinates.
struct Rect {
    int x = 0, y = 0, w = 0, h = 0;
    int area() const { return w * h; }
};

/// Bound levels of the fast search: each overlap rectangle is split into 2^k boxes along its
/// long side, k = 0 .. kBoundLevels-1. Finer levels cost more than the distances they save
/// (measured: docs/synthesis.md).
constexpr int kBoundLevels = 3;
/// The fast search first measures this many candidates of smallest first bound to seed its
/// threshold (counted in fullDistances; they are measured again in the cascade).
constexpr std::size_t kSeedCandidates = 16;

/// Which lower bound the fast search uses.
enum class BoundKind {
    Auto,      ///< spectral when the FFT grid fits (SpectralIndex::fits), boxes otherwise
    Boxes,     ///< hierarchical box sums only
    Spectral,  ///< the spectral bound (throws when the grid does not fit)
};

/// The example's features prepared for searching: every candidate position (cx, cy) in
/// [0, candidatesX) x [0, candidatesY) is the block whose top-left pixel is (cx, cy) of `image`.
class SearchSource {
public:
    /// `image` is the example's feature image, already extended periodically by block-1 pixels
    /// when candidates wrap around (so every candidate block is a plain sub-rectangle).
    SearchSource(FeatureImage image, int block, const Exec& exec, BoundKind bounds = BoundKind::Auto);

    const FeatureImage& image() const { return image_; }
    /// The same image transposed (pixel (x, y) at row x, column y): narrow overlap strips are
    /// read from it along their long side.
    const FeatureImage& transposed() const { return transposed_; }
    int block() const { return block_; }
    int candidatesX() const { return image_.width - block_ + 1; }
    int candidatesY() const { return image_.height - block_ + 1; }
    std::int64_t candidates() const { return std::int64_t(candidatesX()) * candidatesY(); }

    /// Prefix sums of channel c: entry (y, x) (row stride stride()) sums the pixels above and left of it.
    const double* prefix(int c) const {
        return prefix_.data() + std::size_t(c) * std::size_t(stride() * (image_.height + 1));
    }
    std::int64_t stride() const { return image_.width + 1; }
    /// Largest possible rounding error of one box sum of channel c from the prefix sums, or of a direct double sum of
    /// at most block² values of that channel: bounds are deflated by it so they stay safe.
    double guard(int c) const { return guard_[std::size_t(c)]; }
    /// The spectral index, or null when the fast search uses box bounds.
    const SpectralIndex* spectral() const { return spectral_.get(); }

private:
    FeatureImage image_, transposed_;
    int block_;
    std::vector<double, PlaneAllocator<double>> prefix_;  // plane memory: fresh and zero, huge pages
    std::vector<double> guard_;
    std::shared_ptr<const SpectralIndex> spectral_;
};

/// What the new block must match: disjoint overlap rectangles and the values already placed
/// there (per rectangle, per channel, row-major h x w).
struct SearchQuery {
    std::vector<Rect> rects;
    std::vector<std::vector<float>> target;  ///< target[rect][channel * area + row * w + col]
    /// Candidates to skip (verbatim rule): excluded[cy * candidatesX + cx] != 0. Empty = none.
    std::vector<std::uint8_t> excluded;
    double tolerance = 0;  ///< ε
    double floor = 0;      ///< absolute acceptance floor
    /// The acceptance threshold for a best distance d.
    double threshold(double best) const { return std::max((1.0 + tolerance) * best, floor); }
};

struct SearchStats {
    std::int64_t rejectedBySpectralBound = 0;
    std::vector<std::int64_t> rejectedAtLevel = std::vector<std::int64_t>(kBoundLevels, 0);  ///< box bounds
    std::int64_t rejectedByPartialDistance = 0;  ///< fast: stopped once a partial sum passed the threshold
    std::int64_t fullDistances = 0;
    std::int64_t candidates = 0;
};

struct SearchResult {
    std::vector<std::int32_t> accepted;  ///< candidate indices cy * candidatesX + cx, increasing
    double best = 0;
};

/// Independent partial sums along a row in overlapDistance (one AVX-512 register of doubles).
constexpr int kLanes = 8;

/// A query's rectangles and targets as overlapDistance reads them: a rectangle narrower than
/// kLanes and taller than wide is transposed (read from SearchSource::transposed()), so every
/// inner loop runs along the long side.
struct QueryLayout {
    QueryLayout(const SearchQuery& query, int channels);
    std::vector<Rect> rects;  ///< in read orientation
    std::vector<bool> transposed;
    std::vector<std::vector<float>> target;  ///< in read orientation, same layout as SearchQuery::target
};

/// The overlap distance of candidate (cx, cy): Σ over rectangles, channels and pixels of
/// (example − target)², accumulated in double in a fixed order (per row in kLanes lanes). Both
/// searches use it. With a finite `limit`, returns a partial sum > limit as soon as one is
/// reached (the full distance is then > limit too); any value <= limit is the full distance, bit
/// for bit.
double overlapDistance(const SearchSource& source, const QueryLayout& query, int cx, int cy,
                       double limit = std::numeric_limits<double>::infinity());

/// Reference: the full distance of every candidate.
SearchResult searchBrute(const SearchSource& source, const SearchQuery& query, const Exec& exec, SearchStats& stats);
/// Exact fast search; returns exactly what searchBrute returns.
SearchResult searchFast(const SearchSource& source, const SearchQuery& query, const Exec& exec, SearchStats& stats);

}  // namespace ptm::detail
