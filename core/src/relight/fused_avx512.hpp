// SPDX-License-Identifier: Apache-2.0
#pragma once
// The fused AVX-512 kernel of the default mode: packed (and planar) pixels 16 at a time, split,
// relit and interleaved in registers. Included only by rows_kernels.cpp, so it is compiled at
// the avx512 level alone (empty at the others).

#include <array>
#include <cstddef>
#include <cstdint>
#include <type_traits>

#include "relight/deinterleave.hpp"
#include "relight/relight_internal.hpp"

#if !defined(PTMKIT_SIMD_NS)
#error "fused_avx512.hpp belongs to a kernel source (compiled per SIMD level)"
#endif

#if defined(__AVX512F__)
#include <immintrin.h>

namespace ptm::detail::PTMKIT_SIMD_NS {
namespace {

// Packed LRGB pixels (the OpenCV layout), 16 at a time straight from registers: no scratch
// round trip. The arithmetic is lrgbRow's, operation for operation (polyValue's products and
// left-to-right sums, colour * L, then store()'s clamp and rounding; vmaxps/vminps return their
// second operand for NaN, like clamp01's compares), so the bytes equal the planar path's.

// GCC 12 warns (-Wmaybe-uninitialized) inside the unmasked intrinsics built on
// _mm512_undefined_*; the zero-masking forms with a full mask are the same instructions.
constexpr __mmask16 kAll = 0xFFFF;
inline __m512 vmax(__m512 a, __m512 b) { return _mm512_maskz_max_ps(kAll, a, b); }
inline __m512 vmin(__m512 a, __m512 b) { return _mm512_maskz_min_ps(kAll, a, b); }
inline __m128i truncToBytes(__m512 a) { return _mm512_maskz_cvtepi32_epi8(kAll, _mm512_maskz_cvttps_epi32(kAll, a)); }

// Interleaving three channel vectors o[0..2] into 48 consecutive values: output element
// e = 16v + l = 3j + k (vector v, lane l) is pixel j of o[from[k]]; its channel is k = (v + l) % 3.
// As 3 is coprime to 16, one permute per channel puts each pixel j at lane (3j + k) % 16, its lane
// in whichever output vector holds it (pixel 11 (l - k) mod 16 at lane l: 3 * 11 = 1 mod 16).
// The three permuted vectors X[0..2] are then blended with fixed masks: W[u] takes lane l from
// X[(u + l) % 3]. Storing W[u] as output vector (u - t) % 3 makes X[k'] the one output channel
// k = (k' - t) % 3 needs; t is chosen so that X[0] is always o[0] (a one-source permute) and
// X[1], X[2] two-source permutes of (o[1], o[2]). So any colour order is three permutes and six
// blends whose masks are compile-time constants (kept in mask registers), the order being in
// the permute indices and the store offsets. With AVX512_VBMI, bytes take a shorter way: see
// storeInterleaved.
struct Interleave3Plan {
    __m512i lane[3];          // X[k'] lane l <- pixel idx % 16 of o[0] (k' = 0), o[1] / o[2] (+16)
    std::ptrdiff_t store[3];  // W[u] goes to output element store[u] = 16 ((u - t) mod 3)
#if defined(__AVX512VBMI__)
    __m512i bytes;  // byte e of the output <- byte bytes[e] of (o0 o1 as words, o2 as dwords)
#endif
};
Interleave3Plan makeInterleave3Plan(const int from[3]) {
    Interleave3Plan s{};
    int to[3] = {};  // o[s] goes to output channel to[s]
    for (int k = 0; k < 3; ++k) to[from[k]] = k;
    const int t = (3 - to[0]) % 3;
    for (int x = 0; x < 3; ++x) {
        const int k = (x - t + 3) % 3, src = from[k];
        alignas(64) std::int32_t lane[16];
        for (int l = 0; l < 16; ++l) lane[l] = (11 * (l - k + 16)) % 16 + (src == 2 ? 16 : 0);
        s.lane[x] = _mm512_load_si512(lane);
    }
    for (int u = 0; u < 3; ++u) s.store[u] = 16 * ((u - t + 3) % 3);
#if defined(__AVX512VBMI__)
    // Table 0 (bytes 0..63): o0 and o1 packed to words, per 128-bit lane q the words of pixels
    // 4q..4q+3 of o0, then of o1; table 1 (64..127): o2's dwords. Each value is its low byte.
    alignas(64) std::uint8_t bytes[64] = {};
    for (int e = 0; e < 48; ++e) {
        const int j = e / 3, channel = from[e % 3];
        bytes[e] = std::uint8_t(channel == 2 ? 64 + 4 * j : 16 * (j / 4) + 8 * channel + 2 * (j % 4));
    }
    s.bytes = _mm512_load_si512(bytes);
#endif
    return s;
}

inline __m512 clamp01(__m512 v) { return vmin(vmax(v, _mm512_setzero_ps()), _mm512_set1_ps(1.0f)); }
// v * 255 + 0.5: store()'s byte value before its truncation.
inline __m512 scaledForBytes(__m512 v) {
    return _mm512_add_ps(_mm512_mul_ps(v, _mm512_set1_ps(255.0f)), _mm512_set1_ps(0.5f));
}
// trunc(v * 255 + 0.5) as int32.
inline __m512i scaledToInt(__m512 v) { return _mm512_maskz_cvttps_epi32(kAll, scaledForBytes(v)); }

#if defined(__AVX512VBMI__)
// The output bytes of 16 pixels (bytes 0..47, in order) from their products colour * L,
// converted like store(). x[0] and x[1] (the plan's o0, o1) are packed to words with unsigned
// saturation, which does the clamp at 0: so they are only clamped at 1. vmin(one, x) keeps a NaN,
// which truncates to INT_MIN and so saturates to 0 like clamp01's; x <= 0 gives at most 0.5, i.e.
// 0 or a negative int. x[2]'s dwords are used as they are, so it is clamped both ways. One two-table byte permute then
// interleaves: 9 instructions where clamping all, three packs and a byte permute took 13 (the
// fused kernel is bound by its instruction count; -6% from L1).
[[gnu::always_inline]] inline __m512i interleavedBytes(const __m512 x[3], const Interleave3Plan& plan) {
    const __m512 one = _mm512_set1_ps(1.0f);
    const __m512i words = _mm512_packus_epi32(scaledToInt(vmin(one, x[0])), scaledToInt(vmin(one, x[1])));
    return _mm512_permutex2var_epi8(words, plan.bytes, scaledToInt(clamp01(x[2])));
}

// Two blocks' bytes (48 each, from interleavedBytes) as one 64-byte and one 32-byte store:
// the masked 48-byte stores they replace cost 7% of the kernel's time from L1 (every other one
// crosses a cache line).
inline void storeBytePair(__m512i first, __m512i second, std::uint8_t* out) {
    alignas(64) static constexpr std::array<std::uint8_t, 64> kJoin = [] {
        std::array<std::uint8_t, 64> join{};
        for (int e = 0; e < 64; ++e) join[std::size_t(e)] = std::uint8_t(e < 48 ? e : 64 + e - 48);
        return join;
    }();
    _mm512_storeu_si512(out, _mm512_permutex2var_epi8(first, _mm512_load_si512(kJoin.data()), second));
    const __m512i rest = _mm512_maskz_alignr_epi32(kAll, second, second, 4);  // its bytes 16..47 first
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(out + 64), _mm512_maskz_extracti64x4_epi64(0xF, rest, 0));
}
#endif

// The three products colour * L of 16 pixels, converted like store() (clamped; bytes times 255,
// plus 0.5, truncated) and interleaved into out[0..48). With Stream (float only; out 64-byte
// aligned), non-temporal stores: an output larger than the caches is then not read in before
// it is overwritten.
template <class T, bool Stream = false>
[[gnu::always_inline]] inline void storeInterleaved(const __m512 x[3], const Interleave3Plan& plan, T* out) {
#if defined(__AVX512VBMI__)
    if constexpr (std::is_same_v<T, std::uint8_t>) {
        constexpr __mmask64 kOutBytes = (__mmask64(1) << 48) - 1;
        _mm512_mask_storeu_epi8(out, kOutBytes, interleavedBytes(x, plan));
        return;
    }
#endif
    __m512 o[3];
    for (int k = 0; k < 3; ++k) {
        o[k] = clamp01(x[k]);
        if constexpr (std::is_same_v<T, std::uint8_t>) o[k] = scaledForBytes(o[k]);
    }
    const __m512 p[3] = {_mm512_maskz_permutexvar_ps(kAll, plan.lane[0], o[0]),
                         _mm512_maskz_permutex2var_ps(kAll, o[1], plan.lane[1], o[2]),
                         _mm512_maskz_permutex2var_ps(kAll, o[1], plan.lane[2], o[2])};
    // Lanes l % 3 == 0, 1, 2.
    constexpr __mmask16 kThird[3] = {0x9249, 0x2492, 0x4924};
    for (int u = 0; u < 3; ++u) {
        // W[u] lane l from X[(u + l) % 3]: X[1] where l % 3 == (1 - u) % 3, X[2] where (2 - u) % 3.
        const __m512 w =
            _mm512_mask_blend_ps(kThird[(5 - u) % 3], _mm512_mask_blend_ps(kThird[(4 - u) % 3], p[0], p[1]), p[2]);
        if constexpr (std::is_same_v<T, std::uint8_t>)
            _mm_storeu_si128(reinterpret_cast<__m128i*>(out + plan.store[u]), truncToBytes(w));
        else if constexpr (Stream)
            _mm512_stream_ps(out + plan.store[u], w);
        else
            _mm512_storeu_ps(out + plan.store[u], w);
    }
}

// polyValue's operations in its order, on 16 pixels: c[First..First + 6) the coefficients.
struct MonomialVectors {
    __m512 uu, vv, uv, u, v;
};
template <int First, int P>
[[gnu::always_inline]] inline __m512 polynomial(const __m512 (&c)[P], const MonomialVectors& m) {
    __m512 L = _mm512_add_ps(_mm512_mul_ps(c[First], m.uu), _mm512_mul_ps(c[First + 1], m.vv));
    L = _mm512_add_ps(L, _mm512_mul_ps(c[First + 2], m.uv));
    L = _mm512_add_ps(L, _mm512_mul_ps(c[First + 3], m.u));
    L = _mm512_add_ps(L, _mm512_mul_ps(c[First + 4], m.v));
    return _mm512_add_ps(L, c[First + 5]);
}

// Whole 16-pixel blocks of packed pixels whose coefficients are grouped: LRGB with a0..a5 in
// channels 0..5 and the colours in any order in 6..8; RGB with each colour's a0..a5 in one of
// the channel groups 0..5, 6..11, 12..17, in any order (the OpenCV layouts). `blocks` blocks from
// each of R rows, src[r] -> out[r], the rows in lockstep, prefetching `Prefetch` pixels ahead.
// Every channel stays in a register: the indices are compile-time constants, the colour order
// (which group or colour channel each output channel takes) lives in `plan`.
// Not inlined: inlined into defaultRows, GCC reloaded the constants every block (~1.25x the
// time at 512^2).
// With Planar, srcRows are instead the rows of the planes of one row (R = 1), a Ptm's own
// layout: the same arithmetic and stores, so both layouts are rendered alike.
template <class T, PtmFormat K, int R, std::uintptr_t Prefetch, bool Planar = false, bool Stream = false>
[[gnu::noinline]] void fusedBlocks(const float* const* srcRows, int blocks, const Monomials& m,
                                   const Interleave3Plan& plan, T* const* outRows) {
    static_assert(!Planar || R == 1);
    // static: a plain constexpr local would be captured by the generic lambda below, making its
    // arrays variable-length ones on the stack (1.25x the module's relight time at 512^2).
    static constexpr int P = K == PtmFormat::Lrgb ? 9 : 18;
    const MonomialVectors mono{_mm512_set1_ps(m.uu), _mm512_set1_ps(m.vv), _mm512_set1_ps(m.uv), _mm512_set1_ps(m.u),
                               _mm512_set1_ps(m.v)};
    // N blocks of row r from block b, all computed before any is stored: in this order the
    // blocks' transposes and arithmetic overlap (GCC keeps the source order). Pairs, for single
    // LRGB rows of bytes: 7.7 -> 7.2 ns per packed block from L1 on Zen 5, 8.6 -> 7.8 µs for a
    // 128^2 relight through the module. Not for float output (its interleave needs more
    // registers: the module's 128^2 and 512^2 relights were 6% slower), nor for banded rows, which
    // stream from memory (module / planar core at 1024^2: 1.15 -> 1.26x), nor for RGB's 18 channels.
    static constexpr int kPerStep = K == PtmFormat::Lrgb && R == 1 && std::is_same_v<T, std::uint8_t> ? 2 : 1;
    auto run = [&]<int N>(int r, int b) __attribute__((always_inline)) {
        T* const out = outRows[r] + std::ptrdiff_t(b) * 3 * 16;  // read before the stores, which may alias it
        __m512 c[N][P], x[N][3];  // per block its channels, then the values of its three colours
        for (int n = 0; n < N; ++n) {
            if constexpr (Planar)
                for (int k = 0; k < P; ++k) c[n][k] = _mm512_loadu_ps(srcRows[k] + std::ptrdiff_t(b + n) * 16);
            else
                split512::loadBlock<P, Prefetch>(srcRows[r] + std::ptrdiff_t(b + n) * P * 16, c[n]);
            if constexpr (K == PtmFormat::Lrgb) {
                const __m512 L = polynomial<0>(c[n], mono);
                for (int k = 0; k < 3; ++k) x[n][k] = _mm512_mul_ps(c[n][6 + k], L);
            } else {
                x[n][0] = polynomial<0>(c[n], mono);
                x[n][1] = polynomial<6>(c[n], mono);
                x[n][2] = polynomial<12>(c[n], mono);
            }
        }
#if defined(__AVX512VBMI__)
        if constexpr (N == 2 && std::is_same_v<T, std::uint8_t>) {
            storeBytePair(interleavedBytes(x[0], plan), interleavedBytes(x[1], plan), out);
            return;
        }
#endif
        for (int n = 0; n < N; ++n) storeInterleaved<T, Stream>(x[n], plan, out + n * 3 * 16);
    };
    int b = 0;
    for (; b + kPerStep <= blocks; b += kPerStep)
        for (int r = 0; r < R; ++r) run.template operator()<kPerStep>(r, b);
    if (b < blocks)  // the odd block of a pair
        for (int r = 0; r < R; ++r) run.template operator()<1>(r, b);
}

// Streaming stores pay off only for outputs that cannot stay cached: float output of views
// whose coefficients and output together exceed this (measured at 1024², module and core alike).
constexpr std::size_t kStreamBytes = std::size_t(16) << 20;

template <class T>
bool streams(const CoeffView& v, const RgbBuffer<T>& out) {
    const std::size_t pixels = std::size_t(v.width) * std::size_t(v.height);
    return std::is_same_v<T, float> && pixels * (planeCount(v.kind) + 3) * sizeof(float) > kStreamBytes &&
           reinterpret_cast<std::uintptr_t>(out.data) % 64 == 0 && (out.rowStride * sizeof(T)) % 64 == 0;
}

// fusedBlocks with the kind and the streaming-store choice made at run time.
template <class T, int R, std::uintptr_t Prefetch, bool Planar = false>
void blocksOf(PtmFormat kind, bool stream, const float* const* srcRows, int blocks, const Monomials& m,
              const Interleave3Plan& plan, T* const* outRows) {
    auto withKind = [&]<PtmFormat K>() {
        if (stream)
            fusedBlocks<T, K, R, Prefetch, Planar, true>(srcRows, blocks, m, plan, outRows);
        else
            fusedBlocks<T, K, R, Prefetch, Planar, false>(srcRows, blocks, m, plan, outRows);
    };
    if (kind == PtmFormat::Lrgb)
        withKind.template operator()<PtmFormat::Lrgb>();
    else
        withKind.template operator()<PtmFormat::Rgb>();
}

// Whether the fused kernel takes a packed view: its coefficients grouped (see fusedBlocks).
bool fusedLayout(PtmFormat kind, const PackedPixels& packed) {
    if (kind == PtmFormat::Lrgb) {
        for (int q = 0; q < 6; ++q)
            if (packed.channel[q] != q) return false;
        return true;
    }
    for (int colour = 0; colour < 3; ++colour) {
        const int first = packed.channel[6 * colour];
        if (first % 6 != 0) return false;
        for (int i = 1; i < 6; ++i)
            if (packed.channel[6 * colour + i] != first + i) return false;
    }
    return true;
}

// For a fused layout, the plan's order: from[k] = the colour channel (LRGB, 0..2 for channels
// 6..8) or channel group (RGB) that output channel k (colour slot[k]) takes.
Interleave3Plan fusedPlan(PtmFormat kind, const PackedPixels& packed, const int slot[3]) {
    int from[3];
    for (int k = 0; k < 3; ++k)
        from[k] = kind == PtmFormat::Lrgb ? packed.channel[6 + slot[k]] - 6 : packed.channel[6 * slot[k]] / 6;
    return makeInterleave3Plan(from);
}

}  // namespace
}  // namespace ptm::detail::PTMKIT_SIMD_NS
#endif
