// SPDX-License-Identifier: Apache-2.0
#pragma once
// Internals of relighting shared by the relight sources, their tests and the benchmark.

#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "ptm/model.hpp"
#include "ptm/relight.hpp"
#include "simd/simd.hpp"

namespace ptm::detail {

/// The six monomials [lu^2, lv^2, lu lv, lu, lv, 1] of one light: constant for a whole image,
/// so each pixel costs 5 multiply-adds.
struct Monomials {
    float uu, vv, uv, u, v;
    static Monomials of(float lu, float lv) { return {lu * lu, lv * lv, lu * lv, lu, lv}; }
};

// Inline helpers: one copy per SIMD level (see simd/simd.hpp).
inline namespace PTMKIT_PER_LEVEL {

/// L for one pixel's coefficients, always in this order (the reference loop writes the same
/// order, so the two round alike).
inline float polyValue(const Monomials& m, float a0, float a1, float a2, float a3, float a4, float a5) {
    return a0 * m.uu + a1 * m.vv + a2 * m.uv + a3 * m.u + a4 * m.v + a5;
}

/// Luminance weights used for RGB PTMs wherever one polynomial per pixel is needed.
inline constexpr std::array<float, 3> kLumaWeights{0.299f, 0.587f, 0.114f};

/// Clamp to [0, 1]; NaN becomes 0. Written as compares so GCC emits max/min vector instructions.
inline float clamp01(float v) {
    v = v > 0.0f ? v : 0.0f;
    return v < 1.0f ? v : 1.0f;
}

/// Output conversion: floats stay clamped floats; bytes are floor(clamp01(v) * 255 + 0.5).
/// (x + 0.5 >= 0.5 > 0, so truncation equals floor, and the add is exact below 256.)
inline void store(float v, float& out) { out = clamp01(v); }
inline void store(float v, std::uint8_t& out) { out = std::uint8_t(int(clamp01(v) * 255.0f + 0.5f)); }

/// The luminance polynomial of an RGB pixel whose 18 coefficients are c[0..17].
inline void luminanceCoeffs(const float* c, float y[6]) {
    for (int i = 0; i < 6; ++i)
        y[i] = kLumaWeights[0] * c[i] + kLumaWeights[1] * c[6 + i] + kLumaWeights[2] * c[12 + i];
}

}  // namespace PTMKIT_PER_LEVEL

/// Throws ptm::Error unless the view has a size >= 1 and every plane of its kind.
void checkView(const CoeffView& v);
/// Throws ptm::Error unless `out` can hold `width` RGB pixels per row.
template <class T>
void checkOutput(const RgbBuffer<T>& out, int width);

/// Packed views that take the fused kernel (LRGB and RGB with grouped coefficients) of more
/// coefficient bytes than kBandedBytes relight kBands rows, a kBands-th of the image apart, in
/// lockstep (AVX-512; see RowSchedule).
inline constexpr int kBands = 4;
inline constexpr std::size_t kBandedBytes = std::size_t(16) << 20;

inline namespace PTMKIT_PER_LEVEL {

/// Rows per parallelFor chunk: about 16K pixels, depending only on the width (so the
/// chunking, like everything else, is independent of the thread count).
inline std::int64_t rowGrain(int width) { return (16384 + width - 1) / width; }

/// Coefficients of pixel (x, y) into c[0 .. planeCount(kind)).
inline void loadPixel(const CoeffView& v, int x, int y, float* c) {
    const std::ptrdiff_t off = std::ptrdiff_t(y) * v.rowStride + std::ptrdiff_t(x) * v.pixelStride;
    for (int p = 0; p < planeCount(v.kind); ++p) c[p] = v.base[p][off];
}

/// The polynomial normals are taken from: LRGB a0..a5, RGB the luminance polynomial.
inline void normalPolynomial(const float* c, Kind kind, float a[6]) {
    if (kind == Kind::Rgb)
        luminanceCoeffs(c, a);
    else
        for (int i = 0; i < 6; ++i) a[i] = c[i];
}

}  // namespace PTMKIT_PER_LEVEL

/// The least-squares Lambertian vector (albedo times normal) of polynomial a over the dome's
/// lights that face n (lambertianNormal's fit, one step): g = M(n) a.
void lambertianVector(const float a[6], Vec3 n, double g[3]);

/// Malzbender's diffuse gain: the polynomial g*L + (1-g)*T, T the tangent plane of L at the
/// normal's projection (nu, nv); written with the coefficient formulas of docs/relighting.md.
void diffuseGainCoeffs(const float a[6], float nu, float nv, float gain, float out[6]);

/// How the rows of a relight are handed out: work row i < groups stands for the image rows
/// i + k * groups (k < bands), read in lockstep; the work rows after those are the image rows
/// bands * groups.. (the height's remainder), one each. bands == 1: work row i is image row i.
struct RowSchedule {
    int bands = 1, groups = 0;
};

/// What the enhancement modes need besides the view (relight.cpp fills it).
struct Shading {
    float lu, lv;
    Vec3 half;       // Blinn-Phong half vector (specular mode)
    bool highlight;  // false when the light is straight down (no half vector)
    RelightParams params;
};

/// The shading of `light` in `params`' mode; throws ptm::Error for bad parameters or light.
Shading makeShading(Vec3 light, const RelightParams& params);

/// Rows [y0, y1) in an enhancement mode (enhance.cpp; per pixel, any view).
template <class T>
void enhancedRows(const CoeffView& v, const Shading& s, const RgbBuffer<T>& out, const int slot[3], int y0, int y1);

/// The default mode's row kernels, one table per SIMD level (rows_kernels.cpp).
struct RelightKernels {
    /// The schedule of a view: banded for large packed views that the fused kernel takes.
    RowSchedule (*schedule)(const CoeffView& v);
    /// Work rows [w0, w1) of `schedule`, `slot[k]` the colour of output channel k.
    void (*rows8)(const CoeffView& v, const Monomials& m, const RgbBuffer<std::uint8_t>& out, const int slot[3],
                  const RowSchedule& schedule, int w0, int w1);
    void (*rowsFloat)(const CoeffView& v, const Monomials& m, const RgbBuffer<float>& out, const int slot[3],
                      const RowSchedule& schedule, int w0, int w1);
    /// splitPixels<9> and <18> (deinterleave.hpp) at this level, for the tests.
    void (*split9)(const float* src, int n, float* const* dst);
    void (*split18)(const float* src, int n, float* const* dst);
};
PTMKIT_SIMD_TABLES(RelightKernels, kRelightKernels)

/// The table of the active level.
inline const RelightKernels& relightKernels() { return simd::select(kRelightKernelsLevels()); }

}  // namespace ptm::detail
