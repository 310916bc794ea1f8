// SPDX-License-Identifier: Apache-2.0
#pragma once
// Splitting packed interleaved pixels (an OpenCV CV_32FC(9) Mat, an 18-channel RGB PTM buffer)
// into planar rows, so the interleaved view feeds the same row kernels as a planar Ptm.
// With AVX-512, 16 pixels are loaded as P contiguous vectors and transposed with two-source
// permutes; with AVX2, 8 pixels of 9 channels by blends and one permute per channel; the tail
// (18 channels at AVX2, and lower levels) copy element by element. Pure data movement:
// the result is the same bytes either way. Compiled per SIMD level by rows_kernels.cpp.

#include <array>
#include <cstddef>
#include <cstdint>

#include "ptm/model.hpp"
#include "simd/simd.hpp"

#if defined(__AVX2__)
#include <immintrin.h>

#include <utility>
#endif

namespace ptm::detail {

/// An interleaved view whose pixels hold exactly their planes, in any order: pixelStride equals
/// the plane count and the planes of a pixel are a permutation of its channels.
struct PackedPixels {
    const float* data = nullptr;    ///< channel 0 of pixel (0, 0)
    std::array<int, 18> channel{};  ///< channel[q] = the channel (0 .. planes) holding plane q
};

/// True, with `out` filled, when `v` is packed. Only then may a pixel be read as one block:
/// otherwise it may hold channels the view does not cover (alpha, padding), or its planes may
/// live in different arrays. Addresses are compared as integers (the pointers may be unrelated).
bool packedPixels(const CoeffView& v, PackedPixels& out);  // relight.cpp

// The splits: one copy per SIMD level (see simd/simd.hpp).
inline namespace PTMKIT_PER_LEVEL {

#if defined(__AVX512F__)
namespace split512 {

// 16 pixels of 9 channels, in[0..9) = 144 consecutive floats: channel c of pixel j is element
// e = 9j + c, in vector e / 16 at lane e % 16. Permutes are the scarce resource (AMD Zen 4 runs
// one 512-bit permute per cycle, blends two), so the split is a round of blends, then two
// permutes per channel. It works because 3 and 9 are coprime to 16: the lanes a channel needs
// are all distinct at every step, so lane-wise blends can collect them without collisions.
//  Round 1: mix[r][m] takes, from vectors 3m..3m+2, the elements e = 48m + e' with e' = r mod 3
//           (each lane l holds the one e' in 0..47 with e' = l mod 16 and e' = r mod 3).
//  Round 2: lane j of channel c (r = c mod 3) is lane (9j + c) % 16 of mix[r][(9j + c) / 48]:
//           a two-source permute takes the lanes of mix[r][0] and mix[r][1], a masked permute
//           those of mix[r][2] (this replaced two blends and a permute: 18 fewer instructions).
//           Gathering a lane's one element by two blends of mix[r][0..2] and then one permute
//           into pixel order trades a permute for two blends; in the fused relight kernel on
//           Zen 5 that measured the same for 1-4 of the 9 channels and slower for more (8% for
//           all 9), so round 2 stays all permutes.
struct Split9Plan {
    std::uint16_t round1[3][2];  // blend masks: lanes taken from vector 3m+1, from vector 3m+2
    std::int32_t lane[9][16];    // round 2 indices: (9j + c) % 16, +16 when in mix[r][1]
    std::uint16_t fromLast[9];   // round 2: the lanes j taken from mix[r][2]
};
constexpr Split9Plan makeSplit9Plan() {
    Split9Plan s{};
    for (int r = 0; r < 3; ++r)
        for (int e = r; e < 48; e += 3)
            if (e >= 16) s.round1[r][e / 16 - 1] = std::uint16_t(s.round1[r][e / 16 - 1] | (1u << (e % 16)));
    for (int c = 0; c < 9; ++c)
        for (int j = 0; j < 16; ++j) {
            const int e = 9 * j + c, m = e / 48;
            s.lane[c][j] = e % 16 + (m == 1 ? 16 : 0);
            if (m == 2) s.fromLast[c] = std::uint16_t(s.fromLast[c] | (1u << j));
        }
    return s;
}
inline constexpr Split9Plan kSplit9 = makeSplit9Plan();

inline __m512 blend3(__m512 a, __m512 b, __m512 c, const std::uint16_t masks[2]) {
    return _mm512_mask_blend_ps(__mmask16(masks[1]), _mm512_mask_blend_ps(__mmask16(masks[0]), a, b), c);
}

/// Lane j of the result: lane idx[j] % 32 of (a, b) where fromC[j] is clear, else lane
/// idx[j] % 16 of c (the masked permute reads only the low 4 index bits).
inline __m512 permute3(__m512 a, __m512 b, __m512 c, __m512i idx, __mmask16 fromC) {
    return _mm512_mask_permutexvar_ps(_mm512_permutex2var_ps(a, idx, b), fromC, idx, c);
}

// Always inlined: called out of line, its 9 results go through memory (2x the relight time).
[[gnu::always_inline]] inline void split9(const __m512 in[9], __m512 out[9]) {
    __m512 mix[3][3];
    for (int r = 0; r < 3; ++r)
        for (int m = 0; m < 3; ++m) mix[r][m] = blend3(in[3 * m], in[3 * m + 1], in[3 * m + 2], kSplit9.round1[r]);
    for (int c = 0; c < 9; ++c) {
        const __m512* mr = mix[c % 3];
        out[c] = permute3(mr[0], mr[1], mr[2], _mm512_loadu_si512(kSplit9.lane[c]), __mmask16(kSplit9.fromLast[c]));
    }
}

// 16 pixels of 18 channels: split by element parity first (stream h = elements 2k + h, one
// permute per vector); channel 2b + h of pixel j is element 9j + b of stream h.
[[gnu::always_inline]] inline void split18(const __m512 in[18], __m512 out[18]) {
    alignas(64) static constexpr std::int32_t parity[2][16] = {
        {0, 2, 4, 6, 8, 10, 12, 14, 16, 18, 20, 22, 24, 26, 28, 30},
        {1, 3, 5, 7, 9, 11, 13, 15, 17, 19, 21, 23, 25, 27, 29, 31}};
    for (int h = 0; h < 2; ++h) {
        const __m512i idx = _mm512_load_si512(parity[h]);
        __m512 stream[9], t[9];
        for (int n = 0; n < 9; ++n) stream[n] = _mm512_permutex2var_ps(in[2 * n], idx, in[2 * n + 1]);
        split9(stream, t);
        for (int b = 0; b < 9; ++b) out[2 * b + h] = t[b];
    }
}

}  // namespace split512
#endif

#if defined(__AVX512F__)
namespace split512 {

/// How far ahead blocks are prefetched (best of 32..256 for the split-only loop).
inline constexpr std::uintptr_t kPrefetchPixels = 128;

/// The 16 pixels at `block` (P = 9 or 18 floats each) split into out[c] = channel c; the
/// pixels `Prefetch` ahead are prefetched.
template <int P, std::uintptr_t Prefetch = kPrefetchPixels>
[[gnu::always_inline]] inline void loadBlock(const float* block, __m512 out[P]) {
    // The transposes fill the out-of-order window, so the hardware prefetcher alone left the
    // split-only loop waiting on memory (3.0 -> 2.1 ns/px with this prefetch; inside the full
    // relight the gain was within the noise of the loaded machine). Prefetch is a hint that
    // never faults; the address is formed as an integer since it may lie past the buffer.
    const std::uintptr_t ahead = reinterpret_cast<std::uintptr_t>(block) + Prefetch * P * sizeof(float);
    if constexpr (Prefetch > 0)
        for (int k = 0; k < P; ++k) _mm_prefetch(reinterpret_cast<const char*>(ahead + 64 * k), _MM_HINT_T0);
    __m512 in[P];
    for (int k = 0; k < P; ++k) {
        in[k] = _mm512_loadu_ps(block + 16 * k);
        // Kept a plain load: GCC otherwise folds it into round 1's blends as masked loads, which
        // on AMD Zen 5 are twice as slow when they cross cache lines (pixels not 64-byte
        // aligned, e.g. a malloc'd buffer: 2.0 instead of 1.0 ns/px at 1024² from memory).
        asm("" : "+v"(in[k]));
    }
    if constexpr (P == 9)
        split9(in, out);
    else
        split18(in, out);
}

}  // namespace split512
#endif

#if defined(__AVX2__) && !defined(__AVX512F__)
namespace split256 {

// 8 pixels of 9 channels, in[0..9) = 72 consecutive floats: channel c of pixel j is element
// e = 9j + c, in vector j + (j + c) / 8 at lane (j + c) % 8 (9 = 1 mod 8). So for each channel
// every lane is wanted from one vector: blends (one per source vector, immediate masks) collect
// the 8 lanes, one permute puts them in pixel order (2.2 -> 1.1x the planar relight, see
// bench/RESULTS.md "SIMD levels").
constexpr int sourceVector(int c, int lane) {
    const int j = (lane - c) & 7;
    return j + ((j + c) >> 3);
}
constexpr int blendMask(int c, int v) {
    int m = 0;
    for (int lane = 0; lane < 8; ++lane)
        if (sourceVector(c, lane) == v) m |= 1 << lane;
    return m;
}

template <int C, int... V>
[[gnu::always_inline]] inline __m256 channel9(const __m256 in[9], std::integer_sequence<int, V...>) {
    __m256 lanes = _mm256_setzero_ps();
    ((lanes = blendMask(C, V) ? _mm256_blend_ps(lanes, in[V], blendMask(C, V)) : lanes), ...);
    // Lane j of the channel is lane (j + C) % 8 of `lanes`.
    const __m256i order = _mm256_setr_epi32(C & 7, (1 + C) & 7, (2 + C) & 7, (3 + C) & 7, (4 + C) & 7, (5 + C) & 7,
                                            (6 + C) & 7, (7 + C) & 7);
    return _mm256_permutevar8x32_ps(lanes, order);
}

template <int... C>
[[gnu::always_inline]] inline void split9(const float* block, float* const* dst, int i,
                                          std::integer_sequence<int, C...>) {
    __m256 in[9];
    for (int k = 0; k < 9; ++k) in[k] = _mm256_loadu_ps(block + 8 * k);
    (_mm256_storeu_ps(dst[C] + i, channel9<C>(in, std::make_integer_sequence<int, 9>{})), ...);
}

}  // namespace split256
#endif

/// dst[c][i] = src[P * i + c] for the n pixels at src (P = 9 or 18 floats each), c < P.
template <int P>
void splitPixels(const float* src, int n, float* const* dst) {
    static_assert(P == 9 || P == 18);
    int i = 0;
#if defined(__AVX512F__)
    for (; i + 16 <= n; i += 16) {
        __m512 out[P];
        split512::loadBlock<P>(src + std::ptrdiff_t(P) * i, out);
        for (int c = 0; c < P; ++c) _mm512_storeu_ps(dst[c] + i, out[c]);
    }
#elif defined(__AVX2__)
    if constexpr (P == 9)
        for (; i + 8 <= n; i += 8)
            split256::split9(src + std::ptrdiff_t(P) * i, dst, i, std::make_integer_sequence<int, 9>{});
#endif
    for (; i < n; ++i)
        for (int c = 0; c < P; ++c) dst[c][i] = src[std::ptrdiff_t(P) * i + c];
}

}  // namespace PTMKIT_PER_LEVEL
}  // namespace ptm::detail
