#pragma once
// The AVX2 kernel of the default mode for planar views to 8-bit RGB: 16 pixels at a time from
// the planes, relit and interleaved into 48 bytes in registers (the auto-vectorised row loop
// stores its stride-3 bytes one by one, which made it instruction bound). Included only by
// rows_kernels.cpp, so it is compiled at the avx2 level alone (the avx512 level has the fused
// AVX-512 kernel; empty elsewhere). The arithmetic is lrgbRow's / rgbChannelRow's, operation for
// operation (polyValue's products and left-to-right sums, colour * L, store()'s clamp and
// rounding; vmaxps/vminps return their second operand for NaN, like clamp01's compares), so the
// bytes equal the other paths'.

#include <cstddef>
#include <cstdint>

#include "relight/relight_internal.hpp"

#if !defined(PTMKIT_SIMD_NS)
#error "fused_avx2.hpp belongs to a kernel source (compiled per SIMD level)"
#endif

#if defined(__AVX2__) && !defined(__AVX512F__)
#include <immintrin.h>

namespace ptm::detail::PTMKIT_SIMD_NS {
namespace {

struct MonomialVectors8 {
    __m256 uu, vv, uv, u, v;
};

// polyValue on 8 pixels whose coefficients are a[0..6) at pixel offset i.
[[gnu::always_inline]] inline __m256 polynomial8(const float* const* a, std::ptrdiff_t i, const MonomialVectors8& m) {
    __m256 L = _mm256_add_ps(_mm256_mul_ps(_mm256_loadu_ps(a[0] + i), m.uu), _mm256_mul_ps(_mm256_loadu_ps(a[1] + i), m.vv));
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
template <Kind K>
void avx2Blocks8(const float* const* p, int blocks, const Monomials& m, const int slot[3], std::uint8_t* out) {
    const MonomialVectors8 mono{_mm256_set1_ps(m.uu), _mm256_set1_ps(m.vv), _mm256_set1_ps(m.uv),
                                _mm256_set1_ps(m.u), _mm256_set1_ps(m.v)};
    // Per 128-bit lane (8 pixels): xy = channel 0's 8 bytes then channel 1's, z = channel 2's;
    // the lane's 24 output bytes are shuffle(xy) | shuffle(z), 16 then 8 (-1 = zero byte).
    alignas(32) std::int8_t first[2][32], rest[2][32];
    for (int e = 0; e < 24; ++e) {
        const int pixel = e / 3, k = e % 3;
        for (int lane = 0; lane < 2; ++lane) {
            std::int8_t* dst = e < 16 ? &first[0][16 * lane + e] : &rest[0][16 * lane + e - 16];
            std::int8_t* dstZ = e < 16 ? &first[1][16 * lane + e] : &rest[1][16 * lane + e - 16];
            *dst = std::int8_t(k < 2 ? 8 * k + pixel : -1);
            *dstZ = std::int8_t(k == 2 ? pixel : -1);
        }
    }
    for (int lane = 0; lane < 2; ++lane)
        for (int e = 8; e < 16; ++e) rest[0][16 * lane + e] = rest[1][16 * lane + e] = -1;
    const __m256i firstXY = _mm256_load_si256(reinterpret_cast<const __m256i*>(first[0]));
    const __m256i firstZ = _mm256_load_si256(reinterpret_cast<const __m256i*>(first[1]));
    const __m256i restXY = _mm256_load_si256(reinterpret_cast<const __m256i*>(rest[0]));
    const __m256i restZ = _mm256_load_si256(reinterpret_cast<const __m256i*>(rest[1]));
    const float* const* colour[3];
    for (int k = 0; k < 3; ++k) colour[k] = K == Kind::Lrgb ? p + 6 + slot[k] : p + 6 * slot[k];
    for (int b = 0; b < blocks; ++b) {
        __m256i w[3];
        for (int half = 0; half < 2; ++half) {
            const std::ptrdiff_t i = std::ptrdiff_t(b) * 16 + 8 * half;
            __m256i v[3];
            if constexpr (K == Kind::Lrgb) {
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

}  // namespace
}  // namespace ptm::detail::PTMKIT_SIMD_NS
#endif
