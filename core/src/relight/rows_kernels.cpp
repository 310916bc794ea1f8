// SPDX-License-Identifier: Apache-2.0
// The default mode's row kernels, compiled once per SIMD level (simd/simd.hpp): the contiguous
// row loops (auto-vectorised for the level), the gather of strided views, the split of packed
// ones and the fused kernels of the avx2 (fused_avx2.hpp) and avx512 (fused_avx512.hpp) levels. relight.cpp picks the
// level's table.

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <type_traits>

#include "relight/deinterleave.hpp"
#include "relight/fused_avx2.hpp"
#include "relight/fused_avx512.hpp"
#include "relight/relight_internal.hpp"

namespace ptm::detail::PTMKIT_SIMD_NS {
namespace {

// Every pointer is a __restrict parameter so GCC vectorises without runtime alias checks.
// Strided views are split or gathered into contiguous scratch and run through the same kernels;
// packed LRGB (the OpenCV layout) has a fused AVX-512 kernel doing the same operations in the
// same order. With -ffp-contract=off every path rounds alike: identical output (tests check).

template <class T>
void lrgbRow(int n, const Monomials m, const float* __restrict a0, const float* __restrict a1,
             const float* __restrict a2, const float* __restrict a3, const float* __restrict a4,
             const float* __restrict a5, const float* __restrict c0, const float* __restrict c1,
             const float* __restrict c2, T* __restrict out) {
    for (int i = 0; i < n; ++i) {
        const float L = polyValue(m, a0[i], a1[i], a2[i], a3[i], a4[i], a5[i]);
        store(c0[i] * L, out[3 * i + 0]);
        store(c1[i] * L, out[3 * i + 1]);
        store(c2[i] * L, out[3 * i + 2]);
    }
}

// RGB kind, one output channel (every third element of out) at a time: 7 streams per pass.
template <class T>
void rgbChannelRow(int n, const Monomials m, const float* __restrict a0, const float* __restrict a1,
                   const float* __restrict a2, const float* __restrict a3, const float* __restrict a4,
                   const float* __restrict a5, T* __restrict out) {
    for (int i = 0; i < n; ++i) store(polyValue(m, a0[i], a1[i], a2[i], a3[i], a4[i], a5[i]), out[3 * i]);
}

// p[0..planes) = the row's planes; `slot[k]` = which colour (0=R) goes to output channel k.
template <class T>
void loopRow(PtmFormat kind, int n, const Monomials& m, const float* const* p, const int slot[3], T* out) {
    if (kind == PtmFormat::Lrgb) {
        lrgbRow(n, m, p[0], p[1], p[2], p[3], p[4], p[5], p[6 + slot[0]], p[6 + slot[1]], p[6 + slot[2]], out);
        return;
    }
    for (int k = 0; k < 3; ++k) {
        const float* const* q = p + 6 * slot[k];
        rgbChannelRow(n, m, q[0], q[1], q[2], q[3], q[4], q[5], out + k);
    }
}

// loopRow, except at the sse4 and avx2 levels for 8-bit output: whole 16-pixel blocks by
// sse4Blocks8 / avx2Blocks8 (fused_avx2.hpp).
template <class T>
void defaultRow(PtmFormat kind, int n, const Monomials& m, const float* const* p, const int slot[3], T* out) {
#if defined(PTMKIT_RELIGHT_BLOCKS8)
    if constexpr (std::is_same_v<T, std::uint8_t>) {
        const int done = n / 16 * 16;
        if (done > 0) {
            if (kind == PtmFormat::Lrgb)
                PTMKIT_RELIGHT_BLOCKS8<PtmFormat::Lrgb>(p, done / 16, m, slot, out);
            else
                PTMKIT_RELIGHT_BLOCKS8<PtmFormat::Rgb>(p, done / 16, m, slot, out);
            if (done == n) return;
            const float* rest[18];
            for (int q = 0; q < planeCount(kind); ++q) rest[q] = p[q] + done;
            loopRow(kind, n - done, m, rest, slot, out + 3 * std::ptrdiff_t(done));
            return;
        }
    }
#endif
    loopRow(kind, n, m, p, slot, out);
}

// Strided views are gathered in tiles of kTile pixels, so the scratch planes stay in L1.
constexpr int kTile = 256;

// Any other strided view: pixel after pixel, P planes of each into planar scratch.
template <int P>
void gatherTile(const float* const* rows, std::ptrdiff_t pixelStride, int n, float* __restrict dst) {
    for (int i = 0; i < n; ++i)
        for (int q = 0; q < P; ++q) dst[q * kTile + i] = rows[q][std::ptrdiff_t(i) * pixelStride];
}

// Rows read in lockstep by the fused kernel when a packed view streams from memory.
// A packed row is one input stream; the planar core reads nine (one per plane), each of which
// the hardware prefetcher follows on its own. Four rows a quarter of the image apart give the
// prefetchers four streams. opencv_perf_ptm, module / planar core at 1024², five runs each:
// 8-bit 1 thread 1.16-1.33 -> 1.13-1.16, float 2 threads 0.95-1.21 -> 0.91-1.07. Rows taken a
// quarter of the image apart, not of each thread's chunk: with chunk-local bands two threads
// measured 1.3-1.5x (and adjacent rows, or stretches of one row, were slower still). Below
// kBandedBytes (data the last-level cache holds) one row at a time was faster.
// (kBands and kBandedBytes are in relight_internal.hpp, for the tests.)

RowSchedule scheduleOf(const CoeffView& v) {
    RowSchedule s{1, v.height};
#if defined(__AVX512F__)
    PackedPixels packed;
    const std::size_t bytes =
        std::size_t(v.width) * std::size_t(v.height) * std::size_t(planeCount(v.kind)) * sizeof(float);
    if (v.pixelStride != 1 && bytes > kBandedBytes && v.height >= kBands && packedPixels(v, packed) &&
        fusedLayout(v.kind, packed))
        s = {kBands, v.height / kBands};
#endif
    return s;
}

// The image row of a single-row work row.
[[maybe_unused]] int imageRow(const RowSchedule& s, int work) {
    return s.bands == 1 ? work : work - s.groups + s.bands * s.groups;
}

template <class T>
void defaultRows(const CoeffView& v, const Monomials& m, const RgbBuffer<T>& out, const int slot[3],
                 [[maybe_unused]] const RowSchedule& schedule, int w0, int w1) {
    const int y0 = w0, y1 = w1;  // image rows unless banded, which only the fused packed path is
    const int planes = planeCount(v.kind);
    const float* p[18];
    if (v.pixelStride == 1) {  // planar or contiguous: the kernels read the view directly
#if defined(__AVX512F__)
        {  // whole blocks through the packed kernel's code, the tails by the row kernels
            const Interleave3Plan plan = makeInterleave3Plan(slot);  // plane groups are in colour order
            const bool stream = streams(v, out);
            const int blocks = v.width / 16;
            for (int y = y0; y < y1; ++y) {
                const std::ptrdiff_t row = std::ptrdiff_t(y) * v.rowStride;
                for (int q = 0; q < planes; ++q) p[q] = v.base[q] + row;
                T* outRow = out.data + std::ptrdiff_t(y) * out.rowStride;
                blocksOf<T, 1, 0, true>(v.kind, stream, p, blocks, m, plan, &outRow);
                const int x0 = 16 * blocks;
                if (x0 < v.width) {
                    for (int q = 0; q < planes; ++q) p[q] += x0;
                    defaultRow(v.kind, v.width - x0, m, p, slot, outRow + 3 * std::ptrdiff_t(x0));
                }
            }
            if (stream) _mm_sfence();  // streamed stores are weakly ordered: visible before we return
            return;
        }
#endif
        for (int y = y0; y < y1; ++y) {
            const std::ptrdiff_t row = std::ptrdiff_t(y) * v.rowStride;
            for (int q = 0; q < planes; ++q) p[q] = v.base[q] + row;
            defaultRow(v.kind, v.width, m, p, slot, out.data + std::ptrdiff_t(y) * out.rowStride);
        }
        return;
    }
    alignas(64) float scratch[18 * kTile];  // on the stack: no library code compiled at this level
    for (int q = 0; q < planes; ++q) p[q] = scratch + std::size_t(q) * kTile;
    // Packed pixels (the OpenCV layout) are split whole with vector transposes; anything else
    // (extra channels, planes from several arrays) is gathered plane by plane.
    PackedPixels packed;
    const bool isPacked = packedPixels(v, packed);
    float* channelDst[18];
    if (isPacked)
        for (int q = 0; q < planes; ++q) channelDst[packed.channel[q]] = scratch + std::size_t(q) * kTile;
    const float* rows[18];
    // Pixels [x0, width) of row y through scratch tiles.
    auto tiles = [&](int y, int from) {
        for (int x0 = from; x0 < v.width; x0 += kTile) {
            const int n = std::min(kTile, v.width - x0);
            const std::ptrdiff_t off = std::ptrdiff_t(y) * v.rowStride + std::ptrdiff_t(x0) * v.pixelStride;
            if (isPacked && v.kind == PtmFormat::Lrgb) {
                splitPixels<9>(packed.data + off, n, channelDst);
            } else if (isPacked) {
                splitPixels<18>(packed.data + off, n, channelDst);
            } else {
                for (int q = 0; q < planes; ++q) rows[q] = v.base[q] + off;
                if (v.kind == PtmFormat::Lrgb)
                    gatherTile<9>(rows, v.pixelStride, n, scratch);
                else
                    gatherTile<18>(rows, v.pixelStride, n, scratch);
            }
            defaultRow(v.kind, n, m, p, slot, out.data + std::ptrdiff_t(y) * out.rowStride + 3 * std::ptrdiff_t(x0));
        }
    };
#if defined(__AVX512F__)
    const bool fused = isPacked && fusedLayout(v.kind, packed);
    const Interleave3Plan plan = fused ? fusedPlan(v.kind, packed, slot) : Interleave3Plan{};
    // One row at a time, prefetching 256 pixels ahead, measured best on this AMD Zen 5 while the
    // view fits the last-level cache; banded rows (RowSchedule) beyond, prefetching 64 ahead.
    const bool stream = fused && streams(v, out);
#endif
    for (int w = w0; w < w1; ++w) {
#if defined(__AVX512F__)
        if (fused) {  // whole blocks fused, the rows' tails via tiles
            const int blocks = v.width / 16;
            const float* srcRows[kBands];
            T* outRows[kBands];
            int rows[kBands], count = 0;
            if (w < schedule.groups && schedule.bands > 1)
                for (; count < schedule.bands; ++count) rows[count] = w + count * schedule.groups;
            else
                rows[count++] = imageRow(schedule, w);
            for (int r = 0; r < count; ++r) {
                srcRows[r] = packed.data + std::ptrdiff_t(rows[r]) * v.rowStride;
                outRows[r] = out.data + std::ptrdiff_t(rows[r]) * out.rowStride;
            }
            if (count == kBands)
                blocksOf<T, kBands, 64>(v.kind, stream, srcRows, blocks, m, plan, outRows);
            else
                blocksOf<T, 1, 256>(v.kind, stream, srcRows, blocks, m, plan, outRows);
            for (int r = 0; r < count; ++r) tiles(rows[r], 16 * blocks);
            continue;
        }
#endif
        tiles(w, 0);  // unbanded here: work rows are image rows
    }
#if defined(__AVX512F__)
    if (stream) _mm_sfence();  // streamed stores are weakly ordered: visible before we return
#endif
}

}  // namespace

extern const RelightKernels kRelightKernels{scheduleOf, defaultRows<std::uint8_t>, defaultRows<float>, splitPixels<9>,
                                            splitPixels<18>};

}  // namespace ptm::detail::PTMKIT_SIMD_NS
