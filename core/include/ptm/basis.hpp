// SPDX-License-Identifier: Apache-2.0
#pragma once
/// @file basis.hpp
/// Orthonormal bases for the biquadratic PTM polynomial, and the "feature image" synthesis
/// compares pixels in.
///
/// A PTM pixel's luminance L(lu,lv) = a0 lu² + a1 lv² + a2 lu lv + a3 lu + a4 lv + a5 is a point
/// of a 6-dimensional function space. Euclidean distances between the raw a's are not distances
/// between functions; in an orthonormal basis they are: ‖b1 − b2‖² = ∫∫(L1 − L2)² over the
/// basis' domain. Two bases (both Gram-Schmidt of 1, lu, lv, lu·lv, lu², lv² in this order):
///  - Basis::Legendre: orthonormal over the square [-1,1]² (the paper's 2D Legendre basis,
///    with the corrected transform b = M⁻ᵀ·a, docs/format.md "Orthonormal bases");
///  - Basis::Disk: orthonormal over the unit disk lu² + lv² ≤ 1, where lights actually fall.
/// Coefficient order of b: b0 ~ 1, b1 ~ lu, b2 ~ lv, b3 ~ lu·lv, b4 ~ lu², b5 ~ lv².

#include <array>
#include <cstddef>
#include <vector>

#include "ptm/exec.hpp"
#include "ptm/model.hpp"

namespace ptm {

enum class Basis {
    Legendre,  ///< orthonormal over [-1,1]² (the paper)
    Disk,      ///< orthonormal over the unit disk of reachable light directions
};

/// "legendre" / "disk".
const char* basisName(Basis b);

/// b = T·a for one polynomial (a in the PTM order a0..a5, b in the basis order above).
std::array<double, 6> toBasis(Basis basis, const std::array<double, 6>& a);
/// a = T⁻¹·b, the exact inverse of toBasis.
std::array<double, 6> fromBasis(Basis basis, const std::array<double, 6>& b);
/// Area of the basis' domain (4 for the square, π for the disk).
double basisDomainArea(Basis basis);

/// Mean of L over the unit disk of lights: a5 + (a0 + a1) / 4.
inline double diskMean(const float a[6]) { return double(a[5]) + 0.25 * (double(a[0]) + double(a[1])); }

/// LRGB has a scale freedom: (L·s, RGB/s) relights exactly like (L, RGB). Files from different
/// fitters split it differently, so synthesis first brings every pixel to one canonical split:
/// L is scaled so its mean over the light disk is 1 and the colour multiplied by the old mean.
/// Pixels whose mean is below kCanonicalMinMean (black background, a luminance of at most
/// ~1/4 of a byte) are left unchanged: there is no meaningful split to normalise.
constexpr double kCanonicalMinMean = 1e-3;
/// Returns a copy of an LRGB PTM in the canonical split (RGB PTMs are returned unchanged).
Ptm canonicalSplit(const Ptm& ptm, const Exec& exec = {});
/// Returns a copy of an LRGB PTM in the fitter's bounded split: each pixel's colour scaled so its
/// largest component is 1, L carrying the brightness. This is how LRGB leaves the library (fits and
/// synthesis): a dark pixel then holds a small L, not a large L times a colour below one byte step,
/// so an 8-bit file quantises it well. Pixels without a positive finite colour, and RGB PTMs, are
/// returned unchanged.
Ptm boundedSplit(Ptm ptm, const Exec& exec = {});

/// What the feature vector of a pixel is made of.
enum class FeatureSpace {
    Orthonormal,  ///< b = toBasis(a) [+ weighted colour for LRGB]: the default
    Raw,          ///< the raw a0..a5 [+ weighted colour]: the paper's warning, for comparison
    Appearance,   ///< per colour channel the function RGB_c·L in the basis (18 values, LRGB and RGB)
};

struct FeatureParams {
    FeatureSpace space = FeatureSpace::Orthonormal;
    Basis basis = Basis::Legendre;  // measured slightly better than Disk (docs/synthesis.md)
    /// Weight of the colour part of LRGB features. The squared distance of two pixels is
    /// ‖Δb‖² + colourWeight · A · ‖ΔRGB‖², A = basisDomainArea: with weight 1 a colour
    /// difference counts like the same difference of appearance under a uniform unit light
    /// (L ≡ 1, the canonical mean). Ignored for RGB PTMs and the appearance space.
    double colourWeight = 1.0;
    /// Bring LRGB pixels to the canonical split before computing features (see canonicalSplit).
    bool canonical = true;
};

/// A planar float image with any number of channels (channel after channel, rows top first).
struct FeatureImage {
    int width = 0, height = 0, channels = 0;
    std::vector<float> data;

    FeatureImage() = default;
    FeatureImage(int w, int h, int c);
    float* plane(int c) noexcept { return data.data() + std::size_t(c) * std::size_t(width) * std::size_t(height); }
    const float* plane(int c) const noexcept {
        return data.data() + std::size_t(c) * std::size_t(width) * std::size_t(height);
    }
};

/// Number of feature channels for a PTM kind: 9 (LRGB) or 18 (RGB, or the appearance space).
int featureChannels(PtmFormat kind, const FeatureParams& options);

/// The feature image of a PTM.
FeatureImage toFeatures(const Ptm& ptm, const FeatureParams& options, const Exec& exec = {});
/// Back to PTM coefficients (the exact inverse of toFeatures, up to the canonical split).
/// Throws ptm::Error for the appearance space of LRGB (the product RGB·L cannot be split back
/// uniquely) and for a channel count that does not match `kind`.
Ptm fromFeatures(const FeatureImage& features, PtmFormat kind, const FeatureParams& options, const Exec& exec = {});

}  // namespace ptm
