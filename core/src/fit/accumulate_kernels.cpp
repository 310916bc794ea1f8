// SPDX-License-Identifier: Apache-2.0
// The fit's hot loops, compiled once per SIMD level (simd/simd.hpp; fit/accumulate.hpp): the
// accumulation, the 8-pixel LRGB solve and the trimmed fit's normal equations. Built without FMA contraction, so every
// level rounds alike: the sums, and the fit, are identical at every level.

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <type_traits>

#ifdef __AVX2__
#include <immintrin.h>
#endif

#include "fit/accumulate.hpp"
#include "fit/fit_detail.hpp"

namespace ptm::detail::PTMKIT_SIMD_NS {
namespace {

// 8 floats: the accumulators of the hot loop live in registers as these (GCC/Clang vector
// extension; compiles to AVX/SSE/NEON or scalar code as the level allows).
typedef float v8 __attribute__((vector_size(32)));

v8 load8(const float* p) {
    v8 v;
    std::memcpy(&v, p, sizeof v);
    return v;
}

// 8 consecutive samples as floats (integers converted as they are, unscaled).
template <typename T>
v8 load8As(const T* p) {
    if constexpr (std::is_same_v<T, float>) {
        return load8(p);
#ifdef __AVX2__
    } else if constexpr (std::is_same_v<T, std::uint8_t>) {
        // GCC scalarises the generic u8 -> float conversion below; zero-extend + convert instead.
        return v8(_mm256_cvtepi32_ps(_mm256_cvtepu8_epi32(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(p)))));
    } else if constexpr (std::is_same_v<T, std::uint16_t>) {
        return v8(_mm256_cvtepi32_ps(_mm256_cvtepu16_epi32(_mm_loadu_si128(reinterpret_cast<const __m128i*>(p)))));
#endif
    } else {
        // Through int32, which both convert to/from exactly (u8/u16 values fit).
        typedef std::int32_t i8 __attribute__((vector_size(32)));
        typedef T raw8 __attribute__((vector_size(8 * sizeof(T))));
        raw8 r;
        std::memcpy(&r, p, sizeof r);
        return __builtin_convertvector(__builtin_convertvector(r, i8), v8);
    }
}

// The hot loop. The weights of photo i do not depend on the channel, so the 6 sums
// acc[k·kValues + j] = Σ_i w[6i + k]·src[i][j] run straight over the photos' samples as they are
// stored (RGBRGB… or planar scratch), converting to float on the fly: 6 FMAs per sample value,
// 16 values × 6 sums in registers while all N photos stream through. values ≤ kValues.
// src[i] = the bytes of photo i's first sample of the block, holding samples of type T.
// Sums = 3 computes only the first three (an HSH fit's ninth term: 6 + 3), each the same as above.
template <typename T, int Sums = 6>
void accumulate(const std::uint8_t* const* src, int n, const float* w, int values, float* acc) {
    auto at = [src](int i) { return reinterpret_cast<const T*>(src[i]); };
    auto step = [&](int j, auto load) {
        v8 a[Sums][2] = {};
        for (int i = 0; i < n; ++i) {
            const v8 s0 = load(i, j), s1 = load(i, j + 8);
            const float* wi = w + 6 * i;
            for (int k = 0; k < Sums; ++k) {
                a[k][0] += wi[k] * s0;
                a[k][1] += wi[k] * s1;
            }
        }
        for (int k = 0; k < Sums; ++k) {
            std::memcpy(acc + k * kValues + j, &a[k][0], sizeof(v8));
            std::memcpy(acc + k * kValues + j + 8, &a[k][1], sizeof(v8));
        }
    };
    int j = 0;
    for (; j + 16 <= values; j += 16) step(j, [&](int i, int q) { return load8As(at(i) + q); });
    if (j < values) {
        // Tail of a row: zero-padded copies (the stores stay inside acc: kValues is a multiple of 16).
        const int left = values - j;
        step(j, [&](int i, int q) {
            T t[8] = {};
            const int m = std::max(0, std::min(8, left - (q - j)));
            std::memcpy(t, at(i) + q, std::size_t(m) * sizeof(T));
            return load8As(t);
        });
    }
}

void lrgbSolve8(const float* r, const float* meanRow, const Floats8 f[3][6], Floats8 out[9]) {
    lrgbSolve<Floats8>(r, meanRow, f, out);
}

void trimmedNormalEquations(const TrimmedBlock& block, int p, std::uint64_t* keys, double g[36], double b[3][6]) {
    const int n = block.n, nc = block.channels;
    const auto sample = [&](int i, int c) { return block.samples[(std::size_t(i) * nc + c) * kBlock + p]; };
    // The photos in order of luminance, equal ones by index, sorted as 64-bit keys (the
    // luminance's bits made to order as unsigned integers, then the index). keys come in the
    // previous pixel's order, which a neighbour mostly shares: insertion sort from there is
    // nearly linear.
    for (int j = 0; j < n; ++j) {
        const int i = int(keys[j] & 0xFFFFFFFFu);
        float s = 0;
        for (int c = 0; c < nc; ++c) s += sample(i, c);
        float lum = s * block.gains[i];
        if (lum == 0) lum = 0;  // -0 and +0 are equal: ordered by index alone
        std::uint32_t bits;
        std::memcpy(&bits, &lum, sizeof bits);
        bits = bits & 0x80000000u ? ~bits : bits | 0x80000000u;
        keys[j] = std::uint64_t(bits) << 32 | std::uint32_t(i);
    }
    if (n > 128) {
        std::sort(keys, keys + n);
    } else {
        for (int j = 1; j < n; ++j) {
            const std::uint64_t key = keys[j];
            int k = j;
            for (; k > 0 && keys[k - 1] > key; --k) keys[k] = keys[k - 1];
            keys[k] = key;
        }
    }
    // Summed in locals (registers; the outputs may alias nothing, but the compiler cannot know).
    double packed[21] = {}, sums[3][6] = {};
    for (int j = block.trimDark; j < n - block.trimBright; ++j) {
        const int i = int(keys[j] & 0xFFFFFFFFu);
        const double* o = block.outer + 21 * std::size_t(i);
        for (int q = 0; q < 21; ++q) packed[q] += o[q];
        const double* row = block.rows + 6 * std::size_t(i);
        for (int c = 0; c < nc; ++c) {
            const double s = double(sample(i, c)) * block.scale * block.gains[i];
            for (int k = 0; k < 6; ++k) sums[c][k] += row[k] * s;
        }
    }
    for (int r = 0, q = 0; r < 6; ++r)
        for (int c = r; c < 6; ++c, ++q) g[r * 6 + c] = g[c * 6 + r] = packed[q];
    std::memcpy(b, sums, sizeof sums);
}

}  // namespace

extern const AccumulateKernels kAccumulateKernels{
    accumulate<std::uint8_t>,
    accumulate<std::uint16_t>,
    accumulate<float>,
    {accumulate<std::uint8_t, 3>, accumulate<std::uint16_t, 3>, accumulate<float, 3>},
    lrgbSolve8,
    trimmedNormalEquations};

}  // namespace ptm::detail::PTMKIT_SIMD_NS
