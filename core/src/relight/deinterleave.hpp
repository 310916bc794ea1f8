#pragma once
// Splitting packed interleaved pixels (an OpenCV CV_32FC(9) Mat, an 18-channel RGB PTM buffer)
// into planar rows, so the interleaved view feeds the same row kernels as a planar Ptm.
// With AVX-512, 16 pixels are loaded as P contiguous vectors and transposed with two-source
// permutes; the tail (and non-AVX-512 builds) copy element by element. Pure data movement:
// the result is the same bytes either way.

#include <array>
#include <cstddef>
#include <cstdint>

#include "ptm/model.hpp"

#if defined(__AVX512F__)
#include <immintrin.h>
#endif

namespace ptm::detail {

/// An interleaved view whose pixels hold exactly their planes, in any order: pixelStride equals
/// the plane count and the planes of a pixel are a permutation of its channels.
struct PackedPixels {
    const float* data = nullptr;   ///< channel 0 of pixel (0, 0)
    std::array<int, 18> channel{};  ///< channel[q] = the channel (0 .. planes) holding plane q
};

/// True, with `out` filled, when `v` is packed. Only then may a pixel be read as one block:
/// otherwise it may hold channels the view does not cover (alpha, padding), or its planes may
/// live in different arrays. Addresses are compared as integers (the pointers may be unrelated).
inline bool packedPixels(const CoeffView& v, PackedPixels& out) {
    const int planes = planeCount(v.kind);
    if (v.pixelStride != planes) return false;
    int origin = 0;
    for (int q = 1; q < planes; ++q)
        if (reinterpret_cast<std::uintptr_t>(v.base[q]) < reinterpret_cast<std::uintptr_t>(v.base[origin]))
            origin = q;
    const std::uintptr_t lo = reinterpret_cast<std::uintptr_t>(v.base[origin]);
    std::uint32_t seen = 0;
    for (int q = 0; q < planes; ++q) {
        const std::uintptr_t bytes = reinterpret_cast<std::uintptr_t>(v.base[q]) - lo;
        if (bytes % sizeof(float) != 0 || bytes / sizeof(float) >= std::uintptr_t(planes)) return false;
        out.channel[q] = int(bytes / sizeof(float));
        seen |= 1u << out.channel[q];
    }
    if (seen != (1u << planes) - 1) return false;  // a channel twice means another one is not a plane
    out.data = v.base[origin];
    return true;
}

#if defined(__AVX512F__)
namespace split512 {

// Stride-3 split of 48 floats held in vectors a, b, c: lane k of output r is element e = 3k + r.
// As 3 is coprime to 16, the lanes e mod 16 of one output are all distinct: two blends gather
// them into one vector (blends are cheap, permutes are the bottleneck on AMD Zen 4), and one
// single-source permute moves lane e mod 16 to lane k.
struct Stride3Plan {
    std::uint16_t fromB[3], fromC[3];  // blend masks: lanes taken from b, from c
    std::int32_t lane[3][16];          // permute indices
};
constexpr Stride3Plan makeStride3Plan() {
    Stride3Plan s{};
    for (int r = 0; r < 3; ++r)
        for (int k = 0; k < 16; ++k) {
            const int e = 3 * k + r;
            s.lane[r][k] = e % 16;
            if (e / 16 == 1) s.fromB[r] = std::uint16_t(s.fromB[r] | (1u << (e % 16)));
            if (e / 16 == 2) s.fromC[r] = std::uint16_t(s.fromC[r] | (1u << (e % 16)));
        }
    return s;
}
inline constexpr Stride3Plan kStride3 = makeStride3Plan();

inline void split3(__m512 a, __m512 b, __m512 c, __m512 out[3]) {
    for (int r = 0; r < 3; ++r) {
        const __m512 ab = _mm512_mask_blend_ps(__mmask16(kStride3.fromB[r]), a, b);
        const __m512 abc = _mm512_mask_blend_ps(__mmask16(kStride3.fromC[r]), ab, c);
        // The masked form with a full mask: the plain one trips GCC 12's -Wmaybe-uninitialized.
        out[r] = _mm512_mask_permutexvar_ps(abc, __mmask16(0xFFFF), _mm512_loadu_si512(kStride3.lane[r]), abc);
    }
}

// 16 pixels of 9 channels (in[0..9) = 144 consecutive floats) -> out[c] = channel c of each.
// Stage 1 splits by element index mod 3 (stream r = elements 3k + r, 48 of them in 3 vectors);
// channel 3a + r of pixel j is element 3j + a of stream r, so stage 2 splits each stream again.
inline void split9(const __m512 in[9], __m512 out[9]) {
    __m512 stream[3][3];  // [r][m]: vector m of stream r
    for (int m = 0; m < 3; ++m) {
        __m512 t[3];
        split3(in[3 * m], in[3 * m + 1], in[3 * m + 2], t);
        for (int r = 0; r < 3; ++r) stream[r][m] = t[r];
    }
    for (int r = 0; r < 3; ++r) {
        __m512 t[3];
        split3(stream[r][0], stream[r][1], stream[r][2], t);
        for (int a = 0; a < 3; ++a) out[3 * a + r] = t[a];
    }
}

// 16 pixels of 18 channels: split by element parity first (stream h = elements 2k + h, one
// permute per vector); channel 2b + h of pixel j is element 9j + b of stream h.
inline void split18(const __m512 in[18], __m512 out[18]) {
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
/// How far ahead splitPixels prefetches (best of 32..256 on the benchmark machine).
inline constexpr std::uintptr_t kPrefetchPixels = 128;
#endif

/// dst[c][i] = src[P * i + c] for the n pixels at src (P = 9 or 18 floats each), c < P.
template <int P>
void splitPixels(const float* src, int n, float* const* dst) {
    static_assert(P == 9 || P == 18);
    int i = 0;
#if defined(__AVX512F__)
    for (; i + 16 <= n; i += 16) {
        __m512 in[P], out[P];
        const float* block = src + std::ptrdiff_t(P) * i;
        // The transposes fill the out-of-order window, so the hardware prefetcher alone leaves
        // memory idle (measured: ~1.5x slower streaming). Prefetch is a hint that never faults;
        // the address is formed as an integer since it may lie past the buffer.
        const std::uintptr_t ahead = reinterpret_cast<std::uintptr_t>(block) + kPrefetchPixels * P * sizeof(float);
        for (int k = 0; k < P; ++k)
            _mm_prefetch(reinterpret_cast<const char*>(ahead + 64 * k), _MM_HINT_T0);
        for (int k = 0; k < P; ++k) in[k] = _mm512_loadu_ps(block + 16 * k);
        if constexpr (P == 9)
            split512::split9(in, out);
        else
            split512::split18(in, out);
        for (int c = 0; c < P; ++c) _mm512_storeu_ps(dst[c] + i, out[c]);
    }
#endif
    for (; i < n; ++i)
        for (int c = 0; c < P; ++c) dst[c][i] = src[std::ptrdiff_t(P) * i + c];
}

}  // namespace ptm::detail
