// SPDX-License-Identifier: Apache-2.0
#pragma once
// Internals of the fitter shared by fitting, evaluation and tests: the design matrix, sample
// conversion to float, and the per-pixel LRGB solve.

#include <array>
#include <cmath>
#include <cstdint>
#include <string>
#include <span>
#include <vector>

#include "ptm/error.hpp"
#include "ptm/fit.hpp"
#include "simd/simd.hpp"

namespace ptm::detail {

/// The design row of a light: [lu², lv², lu·lv, lu, lv, 1].
inline std::array<double, 6> designRow(const Vec3& l) {
    return {double(l.x) * l.x, double(l.y) * l.y, double(l.x) * l.y, double(l.x), double(l.y), 1.0};
}

/// Everything that depends on the lights only, computed once.
struct Design {
    int n = 0;
    std::vector<std::array<double, 6>> rows;  ///< A, N×6
    std::vector<double> pinv;                 ///< (AᵀA)⁻¹Aᵀ, 6×N row-major
    std::array<double, 36> gram{};            ///< AᵀA
    std::array<float, 21> cholesky{};         ///< upper R with RᵀR = AᵀA, packed row by row
    std::vector<double> hat;                  ///< diagonal of A·pinv
    std::array<double, 6> meanRow{};          ///< mean of the rows (mean L over the lights = meanRow·a)
};
/// Builds the design of already checked lights.
Design makeDesign(std::span<const Vec3> lights);

/// Packed upper Cholesky factor of a symmetric positive 6×6 matrix (row-major full input).
/// Returns false when a pivot is below `relTol` times the largest diagonal entry.
bool cholesky6(const double* g, float* r, double relTol);

/// Index of R(i, j), j >= i, in the packed upper factor.
constexpr int packedIndex(int i, int j) { return i * 6 - i * (i - 1) / 2 + (j - i); }

/// Converts samples to floats in [0,1] (optionally sRGB-linearised) — one LUT for 8/16 bit.
class SampleConverter {
public:
    SampleConverter(SampleType type, bool linearize);
    /// Scale applied to raw integer samples when no LUT is used (1/255, 1/65535, 1).
    float rawScale() const noexcept { return rawScale_; }
    bool usesLut() const noexcept { return !lut_.empty(); }
    /// Writes `count` pixels of row `y` starting at x0 into planar float rows dst[c] (RGB
    /// order; gray fills dst[0] only). `scaled` = true gives [0,1] values; false leaves raw
    /// integer values (× rawScale() gives [0,1]) when that is cheaper.
    void load(const ImageView& v, int y, int x0, int count, float* const* dst, bool scaled) const;

private:
    SampleType type_;
    bool linearize_;
    float rawScale_;
    std::vector<float> lut_;
};

/// sRGB decoding of a value in [0,1].
inline float srgbToLinear(float v) { return v <= 0.04045f ? v / 12.92f : std::pow((v + 0.055f) / 1.055f, 2.4f); }

// One copy per SIMD level: fit/accumulate_kernels.cpp instantiates lrgbSolve for 8 pixels.
inline namespace PTMKIT_PER_LEVEL {

/// Elementwise helpers that work for float and for GCC/Clang vector types alike.
template <typename T>
inline T selectMax(T a, T b) {
    return a > b ? a : b;
}

/// The LRGB solve below, for one pixel (T = float) or 8 pixels at once (T = a float vector).
template <typename T>
void lrgbSolve(const float* r, const float* meanRow, const T f[3][6], T out[9]) {
    // M = (R·F)ᵀ(R·F): the 3×3 matrix whose top eigenvector is the optimal colour direction.
    T rf[6][3];
    for (int i = 0; i < 6; ++i)
        for (int c = 0; c < 3; ++c) {
            T s = f[c][i] * r[packedIndex(i, i)];
            for (int j = i + 1; j < 6; ++j) s += r[packedIndex(i, j)] * f[c][j];
            rf[i][c] = s;
        }
    T m[3][3];
    for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b) {
            T s = rf[0][a] * rf[0][b];
            for (int i = 1; i < 6; ++i) s += rf[i][a] * rf[i][b];
            m[a][b] = s;
        }
    // Power iteration by repeated squaring (M^16), started from the mean colour; normalised by
    // the trace (≥ 0) each time so it never overflows. Converges as (λ2/λ1)^16; where λ2 ≈ λ1 the
    // objective is flat in that plane and any vector of it is nearly optimal.
    for (int it = 0; it < 4; ++it) {
        const T inv = 1.0f / (m[0][0] + m[1][1] + m[2][2] + 1e-30f);
        const T inv2 = inv * inv;
        T sq[3][3];
        for (int a = 0; a < 3; ++a)
            for (int b = a; b < 3; ++b) sq[a][b] = (m[a][0] * m[0][b] + m[a][1] * m[1][b] + m[a][2] * m[2][b]) * inv2;
        for (int a = 0; a < 3; ++a)
            for (int b = 0; b < 3; ++b) m[a][b] = b >= a ? sq[a][b] : sq[b][a];
    }
    const T zero = f[0][0] * 0.0f;
    T mean[3];
    for (int c = 0; c < 3; ++c) {
        T s = f[c][0] * meanRow[0];
        for (int k = 1; k < 6; ++k) s += meanRow[k] * f[c][k];
        mean[c] = selectMax(s, zero) + 1e-12f;
    }
    // Colours are non-negative; a negative component only comes from noise around zero.
    T v[3];
    for (int a = 0; a < 3; ++a) v[a] = selectMax(m[a][0] * mean[0] + m[a][1] * mean[1] + m[a][2] * mean[2], zero);
    T vv = v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
    // No dominant direction: fall back to the mean colour.
    const auto none = vv > 1e-30f;
    for (int a = 0; a < 3; ++a) v[a] = none ? v[a] : mean[a];
    vv = v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
    // For a fixed colour direction v the best polynomial is a = F·v / |v|².
    const T ivv = 1.0f / vv;
    T a[6];
    T meanL = zero;
    for (int k = 0; k < 6; ++k) {
        a[k] = (f[0][k] * v[0] + f[1][k] * v[1] + f[2][k] * v[2]) * ivv;
        meanL += meanRow[k] * a[k];
    }
    // The split of the product a·vᵀ between L and C is free; it is bounded by the photos: C's
    // brightest channel is 1 (the full byte range of the colour planes) and L carries the
    // brightness, |a| <= |F| (a dark pixel gets a small L, never a large L times a tiny colour,
    // which would set the file's coefficient ranges for every pixel). Black under every light
    // (backgrounds): black colour, flat unit luminance.
    const auto lit = meanL > 1e-6f;
    const T vmax = selectMax(selectMax(v[0], v[1]), v[2]);
    const T ivmax = 1.0f / (lit ? vmax : zero + 1.0f);
    for (int k = 0; k < 6; ++k) out[k] = lit ? a[k] * vmax : zero + (k == 5 ? 1.0f : 0.0f);
    for (int c = 0; c < 3; ++c) out[6 + c] = lit ? v[c] * ivmax : zero;
}

}  // namespace PTMKIT_PER_LEVEL

/// LRGB from the per-channel fit F (F[c][k], gray: all three the same) of one pixel: the exact
/// bilinear least-squares optimum (top right singular vector of R·F), split so that the
/// colour's largest component is 1 (L carries the brightness). `r` = packed Cholesky factor of the (possibly weighted)
/// Gram matrix. out = a0..a5, R, G, B.
void lrgbPixel(const float* r, const float* meanRow, const float f[3][6], float out[9]);

/// Solves the 3x3 system m·x = b (Cramer's rule); false when |det m| < minDet.
inline bool solve3(const double m[3][3], const double b[3], double x[3], double minDet = 1e-12) {
    const auto det = [](const double q[3][3]) {
        return q[0][0] * (q[1][1] * q[2][2] - q[1][2] * q[2][1]) - q[0][1] * (q[1][0] * q[2][2] - q[1][2] * q[2][0]) +
               q[0][2] * (q[1][0] * q[2][1] - q[1][1] * q[2][0]);
    };
    const double d = det(m);
    if (!(std::abs(d) >= minDet)) return false;
    for (int k = 0; k < 3; ++k) {
        double q[3][3];
        for (int i = 0; i < 3; ++i)
            for (int j = 0; j < 3; ++j) q[i][j] = j == k ? b[i] : m[i][j];
        x[k] = det(q) / d;
    }
    return true;
}

/// Luminance (channel mean, [0,1] units) of region `r` of `v`, row-major; `r` must lie inside `v`.
std::vector<float> regionLuminance(const ImageView& v, const Rect& r);

/// Validates a view against the expected size / channel count; `what` names it in errors.
void checkView(const ImageView& v, int width, int rows, const std::string& what);

/// Fitters: the output size is within 1..Ptm::kMaxDimension (ptm::Error otherwise).
inline void checkFitSize(int width, int height) {
    if (width < 1 || height < 1 || width > Ptm::kMaxDimension || height > Ptm::kMaxDimension)
        throw Error("image size " + std::to_string(width) + "x" + std::to_string(height) + " is not in 1.." +
                    std::to_string(Ptm::kMaxDimension));
}

/// Fitters: per-image gains, N of them, positive and finite; empty = all 1.
inline std::vector<float> checkedGains(std::vector<float> gains, int n) {
    if (gains.empty()) gains.assign(std::size_t(n), 1.0f);
    if (int(gains.size()) != n)
        throw Error(std::to_string(gains.size()) + " gains for " + std::to_string(n) + " images", {}, "gains");
    for (float g : gains)
        if (!(g > 0) || !std::isfinite(g)) throw Error("gains must be positive and finite", {}, "gains");
    return gains;
}

/// Fitters: per-image RGB gains, N of them or none, positive and finite.
inline void checkColourGains(std::span<const std::array<float, 3>> gains, int n) {
    if (!gains.empty() && int(gains.size()) != n)
        throw Error(std::to_string(gains.size()) + " colour gains for " + std::to_string(n) + " images", {},
                    "colourGains");
    for (std::size_t i = 0; i < gains.size(); ++i)
        for (float g : gains[i])
            if (!(g > 0) || !std::isfinite(g))
                throw Error("light " + std::to_string(i) + ": colour gains must be positive and finite", {},
                            "colourGains");
}

/// Fitters: records that rows [y0, y0 + rows) of image `index` arrived (`seen` is N × height);
/// a row that arrives twice is an error.
inline void markRows(std::vector<std::uint8_t>& seen, int height, int index, int y0, int rows) {
    for (int y = y0; y < y0 + rows; ++y) {
        auto& s = seen[std::size_t(index) * std::size_t(height) + std::size_t(y)];
        if (s) throw Error("image " + std::to_string(index) + ": row " + std::to_string(y) + " added twice");
        s = 1;
    }
}

}  // namespace ptm::detail
