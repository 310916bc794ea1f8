// SPDX-License-Identifier: Apache-2.0
#pragma once
// The AVX2 and SSE4 kernels of the default mode for planar rows to 8-bit RGB: 16 pixels at a time
// from the planes, relit and interleaved into 48 bytes in registers (the auto-vectorised row loop
// stores its stride-3 bytes one by one, which made it instruction bound). Included only by
// rows_kernels.cpp: avx2Blocks8 at the avx2 level, sse4Blocks8 at sse4 (the avx512 level has the
// fused AVX-512 kernel; empty at scalar). PTMKIT_RELIGHT_BLOCKS8 names the one compiled. The arithmetic is lrgbRow's /
// rgbChannelRow's, operation for operation (polyValue's products and left-to-right sums, colour * L, store()'s clamp
// and rounding; vmaxps/vminps return their second operand for NaN, like clamp01's compares), so the bytes equal the
// other paths'.

#include <cstddef>
#include <cstdint>

#include "relight/relight_internal.hpp"

#if !defined(PTMKIT_SIMD_NS)
#error "fused_avx2.hpp belongs to a kernel source (compiled per SIMD level)"
#endif

#if defined(__SSE4_1__) && !defined(__AVX512F__)
#include <immintrin.h>

namespace ptm::detail::PTMKIT_SIMD_NS {
namespace {

// Per 8 pixels: xy = channel 0's 8 bytes then channel 1's, z = channel 2's; the 24 output bytes
// are shuffle(xy) | shuffle(z) by these tables, 16 then 8 (-1 = a zero byte).
struct ByteInterleave24 {
    alignas(16) std::int8_t firstXY[16], firstZ[16], restXY[16], restZ[16];
};
constexpr ByteInterleave24 makeByteInterleave24() {
    ByteInterleave24 t{};
    for (int e = 0; e < 16; ++e) t.restXY[e] = t.restZ[e] = -1;
    for (int e = 0; e < 24; ++e) {
        const int pixel = e / 3, k = e % 3;
        (e < 16 ? t.firstXY[e] : t.restXY[e - 16]) = std::int8_t(k < 2 ? 8 * k + pixel : -1);
        (e < 16 ? t.firstZ[e] : t.restZ[e - 16]) = std::int8_t(k == 2 ? pixel : -1);
    }
    return t;
}
inline constexpr ByteInterleave24 kBytes24 = makeByteInterleave24();

#if defined(__AVX2__)
struct MonomialVectors8 {
    __m256 uu, vv, uv, u, v;
};

// polyValue on 8 pixels whose coefficients are a[0..6) at pixel offset i.
[[gnu::always_inline]] inline __m256 polynomial8(const float* const* a, std::ptrdiff_t i, const MonomialVectors8& m) {
    __m256 L =
        _mm256_add_ps(_mm256_mul_ps(_mm256_loadu_ps(a[0] + i), m.uu), _mm256_mul_ps(_mm256_loadu_ps(a[1] + i), m.vv));
    L = _mm256_add_ps(L, _mm256_mul_ps(_mm256_loadu_ps(a[2] + i), m.uv));
    L = _mm256_add_ps(L, _mm256_mul_ps(_mm256_loadu_ps(a[3] + i), m.u));
    L = _mm256_add_ps(L, _mm256_mul_ps(_mm256_loadu_ps(a[4] + i), m.v));
    return _mm256_add_ps(L, _mm256_loadu_ps(a[5] + i));
}

// store()'s byte value as int32: trunc(clamp01(v) * 255 + 0.5).
[[gnu::always_inline]] inline __m256i byteValues8(__m256 v) {
    v = _mm256_min_ps(_mm256_max_ps(v, _mm256_setzero_ps()), _mm256_set1_ps(1.0f));
    return _mm256_cvttps_epi32(_mm256_add_ps(_mm256_mul_ps(v, _mm256_set1_ps(255.0f)), _mm256_set1_ps(0.5f)));
}

// Two 8-pixel int32 vectors (values 0..255) as 16 words in pixel order.
[[gnu::always_inline]] inline __m256i words16(__m256i lo, __m256i hi) {
    return _mm256_permute4x64_epi64(_mm256_packus_epi32(lo, hi), 0xD8);
}

// Pixels [0, 16 * blocks) of one row: p[q] the row's planes (LRGB a0..a5 then the colours in
// R,G,B order; RGB the three colours' a0..a5), slot[k] the colour of output channel k.
template <PtmFormat K>
void avx2Blocks8(const float* const* p, int blocks, const Monomials& m, const int slot[3], std::uint8_t* out) {
    const MonomialVectors8 mono{_mm256_set1_ps(m.uu), _mm256_set1_ps(m.vv), _mm256_set1_ps(m.uv), _mm256_set1_ps(m.u),
                                _mm256_set1_ps(m.v)};
    // Each 128-bit lane holds 8 pixels (xy and z of kBytes24), so its tables twice.
    auto both = [](const std::int8_t* t) {
        const __m128i v = _mm_load_si128(reinterpret_cast<const __m128i*>(t));
        return _mm256_inserti128_si256(_mm256_castsi128_si256(v), v, 1);
    };
    const __m256i firstXY = both(kBytes24.firstXY), firstZ = both(kBytes24.firstZ);
    const __m256i restXY = both(kBytes24.restXY), restZ = both(kBytes24.restZ);
    const float* const* colour[3];
    for (int k = 0; k < 3; ++k) colour[k] = K == PtmFormat::Lrgb ? p + 6 + slot[k] : p + 6 * slot[k];
    for (int b = 0; b < blocks; ++b) {
        __m256i w[3];
        for (int half = 0; half < 2; ++half) {
            const std::ptrdiff_t i = std::ptrdiff_t(b) * 16 + 8 * half;
            __m256i v[3];
            if constexpr (K == PtmFormat::Lrgb) {
                const __m256 L = polynomial8(p, i, mono);
                for (int k = 0; k < 3; ++k) v[k] = byteValues8(_mm256_mul_ps(_mm256_loadu_ps(*colour[k] + i), L));
            } else {
                for (int k = 0; k < 3; ++k) v[k] = byteValues8(polynomial8(colour[k], i, mono));
            }
            for (int k = 0; k < 3; ++k) w[k] = half == 0 ? v[k] : words16(w[k], v[k]);
        }
        const __m256i xy = _mm256_packus_epi16(w[0], w[1]);  // lane h: ch0 px 8h..8h+7, ch1 same
        const __m256i z = _mm256_packus_epi16(w[2], w[2]);
        const __m256i head = _mm256_or_si256(_mm256_shuffle_epi8(xy, firstXY), _mm256_shuffle_epi8(z, firstZ));
        const __m256i tail = _mm256_or_si256(_mm256_shuffle_epi8(xy, restXY), _mm256_shuffle_epi8(z, restZ));
        std::uint8_t* o = out + std::ptrdiff_t(b) * 48;
        _mm_storeu_si128(reinterpret_cast<__m128i*>(o), _mm256_castsi256_si128(head));
        _mm_storel_epi64(reinterpret_cast<__m128i*>(o + 16), _mm256_castsi256_si128(tail));
        _mm_storeu_si128(reinterpret_cast<__m128i*>(o + 24), _mm256_extracti128_si256(head, 1));
        _mm_storel_epi64(reinterpret_cast<__m128i*>(o + 40), _mm256_extracti128_si256(tail, 1));
    }
}
#define PTMKIT_RELIGHT_BLOCKS8 avx2Blocks8
#else
// The same with 4-pixel vectors (the sse4 level): one 8-pixel group at a time.
[[gnu::always_inline]] inline __m128 polynomial4(const float* const* a, std::ptrdiff_t i, const __m128 m[5]) {
    __m128 L = _mm_add_ps(_mm_mul_ps(_mm_loadu_ps(a[0] + i), m[0]), _mm_mul_ps(_mm_loadu_ps(a[1] + i), m[1]));
    L = _mm_add_ps(L, _mm_mul_ps(_mm_loadu_ps(a[2] + i), m[2]));
    L = _mm_add_ps(L, _mm_mul_ps(_mm_loadu_ps(a[3] + i), m[3]));
    L = _mm_add_ps(L, _mm_mul_ps(_mm_loadu_ps(a[4] + i), m[4]));
    return _mm_add_ps(L, _mm_loadu_ps(a[5] + i));
}

[[gnu::always_inline]] inline __m128i byteValues4(__m128 v) {
    v = _mm_min_ps(_mm_max_ps(v, _mm_setzero_ps()), _mm_set1_ps(1.0f));
    return _mm_cvttps_epi32(_mm_add_ps(_mm_mul_ps(v, _mm_set1_ps(255.0f)), _mm_set1_ps(0.5f)));
}

template <PtmFormat K>
void sse4Blocks8(const float* const* p, int blocks, const Monomials& m, const int slot[3], std::uint8_t* out) {
    const __m128 mono[5] = {_mm_set1_ps(m.uu), _mm_set1_ps(m.vv), _mm_set1_ps(m.uv), _mm_set1_ps(m.u),
                            _mm_set1_ps(m.v)};
    auto load = [](const std::int8_t* t) { return _mm_load_si128(reinterpret_cast<const __m128i*>(t)); };
    const __m128i firstXY = load(kBytes24.firstXY), firstZ = load(kBytes24.firstZ);
    const __m128i restXY = load(kBytes24.restXY), restZ = load(kBytes24.restZ);
    const float* const* colour[3];
    for (int k = 0; k < 3; ++k) colour[k] = K == PtmFormat::Lrgb ? p + 6 + slot[k] : p + 6 * slot[k];
    for (int g = 0; g < 2 * blocks; ++g) {  // 8-pixel groups
        __m128i v[2][3];
        for (int half = 0; half < 2; ++half) {
            const std::ptrdiff_t i = std::ptrdiff_t(g) * 8 + 4 * half;
            if constexpr (K == PtmFormat::Lrgb) {
                const __m128 L = polynomial4(p, i, mono);
                for (int k = 0; k < 3; ++k) v[half][k] = byteValues4(_mm_mul_ps(_mm_loadu_ps(*colour[k] + i), L));
            } else {
                for (int k = 0; k < 3; ++k) v[half][k] = byteValues4(polynomial4(colour[k], i, mono));
            }
        }
        __m128i w[3];
        for (int k = 0; k < 3; ++k) w[k] = _mm_packus_epi32(v[0][k], v[1][k]);
        const __m128i xy = _mm_packus_epi16(w[0], w[1]), z = _mm_packus_epi16(w[2], w[2]);
        std::uint8_t* o = out + std::ptrdiff_t(g) * 24;
        _mm_storeu_si128(reinterpret_cast<__m128i*>(o),
                         _mm_or_si128(_mm_shuffle_epi8(xy, firstXY), _mm_shuffle_epi8(z, firstZ)));
        _mm_storel_epi64(reinterpret_cast<__m128i*>(o + 16),
                         _mm_or_si128(_mm_shuffle_epi8(xy, restXY), _mm_shuffle_epi8(z, restZ)));
    }
}
#define PTMKIT_RELIGHT_BLOCKS8 sse4Blocks8
#endif

}  // namespace
}  // namespace ptm::detail::PTMKIT_SIMD_NS
#endif
