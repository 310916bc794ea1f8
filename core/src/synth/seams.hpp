// SPDX-License-Identifier: Apache-2.0
#pragma once
// Seams between a new block and what is already placed: the overlap rectangles, the
// minimum-error boundary cut (dynamic programming) and the per-pixel merge weights.
//
// A block of size B has overlaps on up to four sides (left, top; right and bottom only when a
// tileable output wraps onto its first column / row). The cut boundary is stored as 4·B indices:
//   L[r] (r < B): pixels c >= L[r] of row r are on the new side of the left cut (0 = no cut),
//   R[r]:         pixels c <  R[r] are on the new side of the right cut (B = no cut),
//   T[c]:         pixels r >= T[c] of column c are below the top cut (0 = no cut),
//   D[c]:         pixels r <  D[c] are above the bottom cut (B = no cut).
// A pixel belongs to the new block when it is on the new side of every cut. When both a left
// and a top overlap exist, the two cuts start from one common point in the corner square (the
// point minimising the sum of both paths' costs), so the L-shaped boundary is one connected seam.

#include <cstdint>
#include <vector>

#include "ptm/synth.hpp"
#include "search/search.hpp"

namespace ptm::detail {

/// The disjoint rectangles the overlaps of a placement cover (left and right strips full height,
/// top and bottom strips between them). Empty rectangles are omitted.
std::vector<Rect> overlapRects(const BlockPlacement& p, int block);

/// The minimum-error boundary for per-pixel costs `cost` (B x B, row-major; only overlap pixels
/// are read). Returns the 4·B indices described above.
std::vector<std::int16_t> minimumErrorBoundary(const BlockPlacement& p, int block, const std::vector<double>& cost);

/// Merge weights of the new block (B x B, row-major): 1 = new pixel, 0 = keep the old one.
/// Outside the overlaps the weight is always 1.
std::vector<float> blockWeights(const BlockPlacement& p, int block, SeamMode seam, int feather);

}  // namespace ptm::detail
