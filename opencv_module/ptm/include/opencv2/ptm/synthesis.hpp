// SPDX-License-Identifier: Apache-2.0
// This file is part of ptmkit's OpenCV module (cv::ptm).

#ifndef OPENCV_PTM_SYNTHESIS_HPP
#define OPENCV_PTM_SYNTHESIS_HPP

#include "opencv2/ptm/types.hpp"

namespace cv {
namespace ptm {

//! @addtogroup ptm
//! @{

/// How neighbouring blocks are merged.
enum SynthesisSeam {
    SEAM_CUT = 0,    ///< minimum-error boundary cut by dynamic programming @cite EfrosFreeman2001
    SEAM_BLEND = 1,  ///< linear alpha blend across the overlap @cite HelOr2003
};
/// How candidate blocks are searched; both pick exactly the same blocks.
enum SynthesisSearch {
    SEARCH_FAST = 0,   ///< exact lower bounds (the spectral bound; box sums for examples too large for it) reject most
                       ///< candidates early
    SEARCH_BRUTE = 1,  ///< the reference: full distance of every candidate
};
/// The space pixels are compared in.
enum SynthesisFeatureSpace {
    FEATURE_ORTHONORMAL = 0,  ///< polynomial in an orthonormal basis (+ weighted color for LRGB)
    FEATURE_RAW = 1,          ///< the raw a0..a5 (+ color): the paper's counter-example
    FEATURE_APPEARANCE = 2,   ///< per color channel the function color·L in the basis (18 values)
};
/// Orthonormal basis of the polynomial space.
enum SynthesisBasis {
    BASIS_LEGENDRE = 0,  ///< orthonormal over the square [-1,1]² (2D Legendre, @cite HelOr2003)
    BASIS_DISK = 1,      ///< orthonormal over the unit disk, where light directions fall
};

/** @brief Parameters of synthesizePTM: every parameter of the ptmkit engine, with its defaults.

The defaults work on examples of 64×64 pixels and up. The constructor sets them (OpenCV's Python
generator cannot read member initialisers).
*/
struct CV_EXPORTS_W_SIMPLE SynthesisParams {
    CV_WRAP SynthesisParams()
        : blockSize(32),
          overlap(0),
          tolerance(0.1),
          seam(SEAM_CUT),
          feather(0),
          search(SEARCH_FAST),
          seed(0),
          tileable(false),
          wrapExample(false),
          featureSpace(FEATURE_ORTHONORMAL),
          basis(BASIS_LEGENDRE),
          colorWeight(1.0),
          canonicalSplit(true),
          preventVerbatim(true),
          verbatimRadius(1),
          errorFloor(0.02) {}
    CV_PROP_RW int blockSize;     ///< block size B (square blocks, pixels); default 32
    CV_PROP_RW int overlap;       ///< overlap between blocks; 0 (default) = round(blockSize / 6), at least 1
    CV_PROP_RW double tolerance;  ///< ε: pick at random among candidates with error <= (1+ε)·best; default 0.1
    CV_PROP_RW int seam;          ///< a #SynthesisSeam; default SEAM_CUT
    CV_PROP_RW int feather;       ///< SEAM_CUT: soften the cut over this many pixels (0, the default: hard)
    CV_PROP_RW int search;        ///< a #SynthesisSearch; default SEARCH_FAST
    /// Random seed; default 0. An `int`, the widest integer property OpenCV 4.6's Python converters
    /// read; negative values are used as their 64-bit two's complement.
    CV_PROP_RW int seed;
    CV_PROP_RW bool tileable;     ///< the output wraps around: copies of it tile without a seam; default false
    CV_PROP_RW bool wrapExample;  ///< candidate blocks may wrap around the example's edges; default false
    CV_PROP_RW int featureSpace;  ///< a #SynthesisFeatureSpace; default FEATURE_ORTHONORMAL
    CV_PROP_RW int basis;         ///< a #SynthesisBasis; default BASIS_LEGENDRE (the engine's, measured better)
    /// Weight of the color part of LRGB features (1, the default: a color difference counts like the
    /// same difference of appearance under a uniform unit light).
    CV_PROP_RW double colorWeight;
    CV_PROP_RW bool canonicalSplit;  ///< normalise each LRGB pixel's (L, color) split first; default true
    /// Exclude candidates that continue a neighbour's source position (within verbatimRadius
    /// pixels), and accept errors up to errorFloor · overlap pixels · the example's variance, so
    /// the output does not become long verbatim copies of the example. Defaults: true, 1, 0.02.
    CV_PROP_RW bool preventVerbatim;
    CV_PROP_RW int verbatimRadius;
    CV_PROP_RW double errorFloor;
};

/** @brief Synthesizes a PTM of any size from an example PTM, by block quilting of per-pixel
functions @cite HelOr2003 @cite EfrosFreeman2001.

The same inputs and seed give the same output on any number of threads.

@param example `CV_32FC(9)` or `CV_32FC(18)` coefficients, at least blockSize in each dimension.
@param size size of the result.
@param result coefficients of the same type as `example`. LRGB pixels come out in the canonical
(L, color) split; they relight like the example's pixels they were copied from.
@param params synthesis parameters.
@param map optional: `CV_32FC2` of `size`, per output pixel the (x, y) of the example pixel it was
taken from (for blended seams, the source with the largest weight).
*/
CV_EXPORTS_W void synthesizePTM(InputArray example, Size size, OutputArray result,
                                const SynthesisParams& params = SynthesisParams(), OutputArray map = noArray());

/** @brief Applies a synthesis map to another image of the example's size (a normal map, an albedo,
a PTM of the same scene fitted differently): dst(y, x) = src(map(y, x)).

@param map `CV_32FC2` source coordinates, as written by synthesizePTM: integral values inside `src`.
@param src `CV_8U`, `CV_16U`, `CV_16S` or `CV_32F` (depths that float holds exactly), any number of
channels, the size of the synthesis example.
@param dst of the map's size, `src`'s type.
*/
CV_EXPORTS_W void applySynthesisMap(InputArray map, InputArray src, OutputArray dst);

//! @}

}  // namespace ptm
}  // namespace cv

#endif  // OPENCV_PTM_SYNTHESIS_HPP
