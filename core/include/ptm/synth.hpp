// SPDX-License-Identifier: Apache-2.0
#pragma once
/// @file synth.hpp
/// Reflectance texture synthesis: block quilting of a PTM in an orthonormal function space
/// (Hel-Or, Malzbender, Gelb, "Synthesis of Reflectance Function Textures from Examples"),
/// with an exact fast candidate search. See docs/synthesis.md.
///
///     ptm::SynthesisParams p;            // defaults: block 32, overlap 32/6, ε 0.1, cut seams
///     p.seed = 7;
///     ptm::SynthesisResult r = ptm::synthesize(example, 512, 512, p);
///     ptm::writePtm("big.ptm", r.ptm);
///     auto normals = ptm::applySynthesisMap(r.map, exampleNormals, example.width(), example.height(), 3);
///
/// Results depend only on (example, size, params without exec): the same seed gives the same
/// bytes on any thread count, and the fast search picks exactly what brute force picks.

#include <cstdint>
#include <span>
#include <vector>

#include "ptm/basis.hpp"
#include "ptm/exec.hpp"
#include "ptm/model.hpp"
#include "ptm/rti.hpp"

namespace ptm {

enum class SeamMode {
    Cut,    ///< minimum-error boundary cut by dynamic programming (Efros & Freeman)
    Blend,  ///< linear alpha blend across the overlap (the paper)
};
enum class SearchMode {
    Fast,   ///< exact: lower bounds (spectral, or box sums) reject candidates, survivors are measured
    Brute,  ///< the reference: the full distance of every candidate
};

struct SynthesisParams {
    int block = 32;          ///< block size B (pixels, square)
    int overlap = 0;         ///< overlap O between neighbouring blocks; 0 = round(B / 6), at least 1
    double tolerance = 0.1;  ///< ε: pick among candidates with error <= (1 + ε) · best (0 = the best)
    SeamMode seam = SeamMode::Cut;
    int feather = 0;  ///< cut seams: soften the cut over this many pixels (0 = hard cut)
    SearchMode search = SearchMode::Fast;
    std::uint64_t seed = 0;
    bool tileable = false;     ///< the output wraps around: copies of it tile without a seam
    bool wrapExample = false;  ///< candidates may wrap around the example's edges (periodic examples)
    FeatureOptions features;   ///< the space pixels are compared in (basis, colour weight, ...)

    /// Verbatim-copy prevention. The block that continues a neighbour's source position has an
    /// overlap error of ~0, so (1+ε)·best would collapse to it and the output would become long
    /// verbatim runs of the example. With preventVerbatim, candidates whose source offset lies
    /// within `verbatimRadius` pixels (Chebyshev) of an already placed neighbour's offset are
    /// excluded, and the acceptance threshold is max((1+ε)·best, floor), where
    /// floor = errorFloor · (overlap pixels) · σ², σ² = the example's total feature variance
    /// per pixel (unrelated patches differ by ~2σ² per pixel).
    bool preventVerbatim = true;
    int verbatimRadius = 1;
    double errorFloor = 0.02;

    Exec exec;  ///< threads, progress (per block) and cancellation
};

/// One placed block: where it went, where it came from, and how it was merged. Enough to
/// repeat the synthesis exactly on any other image of the example's size.
struct BlockPlacement {
    int outX = 0, outY = 0;  ///< top-left corner on the synthesis canvas
    int srcX = 0, srcY = 0;  ///< top-left corner in the example (wraps when wrapExample)
    int overlapLeft = 0, overlapRight = 0, overlapTop = 0, overlapBottom = 0;
    /// Cut seams: 4·B boundary indices (left, right, top, bottom cut; see docs/synthesis.md).
    std::vector<std::int16_t> boundary;
};

/// The source-coordinate map of a synthesis.
struct SynthesisMap {
    int width = 0, height = 0;                ///< output size
    int exampleWidth = 0, exampleHeight = 0;  ///< the example it indexes
    /// Per output pixel (row-major, top row first): the example pixel it came from. A blended
    /// pixel (alpha-blend seams, feathered cuts) holds the source with the largest weight in
    /// the blend (ties: the block placed later), and `weight` that source's weight; pixels
    /// copied from one source have weight 1.
    std::vector<std::int32_t> sourceX, sourceY;
    std::vector<float> weight;

    /// The exact recipe (empty for a map read from a file): block placements in order, the canvas
    /// they were composed on (cropped to width x height at the end) and the merge rule.
    int block = 0, canvasWidth = 0, canvasHeight = 0;
    bool wrapsOutput = false;  ///< tileable synthesis: the canvas is a torus of the output size
    SeamMode seam = SeamMode::Cut;
    int feather = 0;
    std::vector<BlockPlacement> blocks;
};

/// What the search did, over the whole synthesis.
struct SynthesisStats {
    int blocks = 0;
    std::int64_t candidates = 0;  ///< candidate evaluations (blocks x candidate positions)
    /// Fast search with box bounds (examples too large for the spectral bound): fraction of all
    /// candidate evaluations rejected by the box bound at level k, k = 0..2 (each overlap strip
    /// split into 1, 2, 4 boxes); zeros with the spectral bound, empty for brute force.
    std::vector<double> rejectedAtLevel;
    /// Fast search: fraction rejected by the spectral bound (the exact distance over the
    /// example's principal feature channels, by FFT correlation; docs/synthesis.md).
    double rejectedBySpectralBound = 0;
    /// Fast search: fraction of survivors of every bound dropped while measuring, once the partial
    /// sum of their distance passed the threshold (the paper's partial-distance rejection).
    double rejectedByPartialDistance = 0;
    double fullDistanceFraction = 0;  ///< fraction whose full distance was computed
    double meanAccepted = 0;          ///< mean size of the set the random pick chose from (blocks with overlaps)
    double seconds = 0;               ///< wall time of synthesize()
};

struct SynthesisResult {
    Ptm ptm;  ///< same kind as the example; LRGB pixels are in the canonical split
    SynthesisMap map;
    SynthesisStats stats;
};

/// Synthesizes a width x height PTM from `example`. Throws ptm::Error naming the parameter for
/// bad parameters (block larger than the example, overlap >= block, output smaller than a
/// block, a tileable output whose last block would overlap both neighbours by more than the
/// block, non-finite tolerance, ...), ptm::Cancelled when the progress callback says stop.
SynthesisResult synthesize(const Ptm& example, int width, int height, const SynthesisParams& params = {});

/// An HSH synthesis: the output .rti (the example's bands, terms and byte grid), its map, stats.
struct RtiSynthesisResult {
    Rti rti;
    SynthesisMap map;
    SynthesisStats stats;
};

/// Synthesizes a width x height HSH image from `example` with the same quilting, seams, search
/// and guarantees as for PTMs. Pixels are compared as their coefficient vectors (bands x terms
/// channels: 27 for order 3, 12 for order 2): the HSH basis is orthonormal over the hemisphere of
/// lights, so that is the L2 distance of the reflectance functions. params.features is unused.
RtiSynthesisResult synthesize(const Rti& example, int width, int height, const SynthesisParams& params = {});

/// Checks parameters without synthesizing (what synthesize() throws, it throws).
void validateSynthesisParams(int exampleWidth, int exampleHeight, int width, int height, const SynthesisParams& params);

/// Applies a map to any interleaved float image of the example's size (`channels` values per
/// pixel, rows top first): with a recipe, repeats the exact merge (blends included), otherwise
/// copies each pixel from its source. Returns width x height x channels floats.
std::vector<float> applySynthesisMap(const SynthesisMap& map, std::span<const float> image, int width, int height,
                                     int channels, const Exec& exec = {});
/// The same for a PTM of the example's size (e.g. the example fitted differently). LRGB pixels
/// are brought to the canonical split first, so applying a synthesis' map to its own example
/// reproduces its ptm exactly.
Ptm applySynthesisMap(const SynthesisMap& map, const Ptm& example, const Exec& exec = {});

}  // namespace ptm
