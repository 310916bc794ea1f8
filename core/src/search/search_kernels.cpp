// SPDX-License-Identifier: Apache-2.0
// The synthesis search's hot loops, compiled once per SIMD level (simd/simd.hpp;
// search/search_kernels.hpp). The same operations in the same order as the baseline code had
// them, built without FMA contraction: every level computes the same values bit for bit.

#include <bit>
#include <cfloat>
#include <cmath>
#include <cstring>
#include <limits>

#if defined(__SSE2__)
#include <immintrin.h>
#endif

#include "search/search.hpp"
#include "search/search_kernels.hpp"

// Lanes values only pass between functions of this file (internal linkage, inlined), so GCC's
// note that their calling convention depends on the vector extensions enabled does not apply.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wpsabi"
#endif

namespace ptm::detail::PTMKIT_SIMD_NS {
namespace {

// One row of a tile as a SIMD value: kFftLanes doubles as a few vectors of the level's native
// width (GCC/Clang vector extension). A single 64-byte vector would be lowered to the same
// instructions below avx512, but its loads and stores went through the stack (measured: a third
// of the FFT's instructions at avx2). Elementwise operations: the same values at every width.
// Unaligned loads and stores through memcpy.
#if defined(__AVX512F__)
constexpr int kNativeLanes = 8;
#elif defined(__AVX__)
constexpr int kNativeLanes = 4;
#else
constexpr int kNativeLanes = 2;
#endif
constexpr int kParts = kFftLanes / kNativeLanes;
using Native = double __attribute__((vector_size(kNativeLanes * sizeof(double))));
struct Lanes {
    Native part[kParts];
};
template <class Op>
Lanes elementwise(const Lanes& a, const Lanes& b, Op op) {
    Lanes r;
    for (int k = 0; k < kParts; ++k) r.part[k] = op(a.part[k], b.part[k]);
    return r;
}
Lanes operator+(const Lanes& a, const Lanes& b) {
    return elementwise(a, b, [](const Native& x, const Native& y) { return x + y; });
}
Lanes operator-(const Lanes& a, const Lanes& b) {
    return elementwise(a, b, [](const Native& x, const Native& y) { return x - y; });
}
Lanes operator*(const Lanes& a, const Lanes& b) {
    return elementwise(a, b, [](const Native& x, const Native& y) { return x * y; });
}
Lanes operator-(const Lanes& a) {
    Lanes r;
    for (int k = 0; k < kParts; ++k) r.part[k] = -a.part[k];
    return r;
}

Lanes load(const double* p) {
    Lanes v;
    for (int k = 0; k < kParts; ++k) std::memcpy(&v.part[k], p + k * kNativeLanes, sizeof(Native));
    return v;
}
void store(double* p, const Lanes& v) {
    for (int k = 0; k < kParts; ++k) std::memcpy(p + k * kNativeLanes, &v.part[k], sizeof(Native));
}
// The lanes in reverse order (a permutation: exact).
Lanes reversed(const Lanes& a) {
    Lanes r;
    for (int k = 0; k < kParts; ++k)
        for (int l = 0; l < kNativeLanes; ++l) r.part[k][l] = a.part[kParts - 1 - k][kNativeLanes - 1 - l];
    return r;
}
Lanes broadcast(double x) {
    Lanes v;
    for (int k = 0; k < kParts; ++k)
        for (int l = 0; l < kNativeLanes; ++l) v.part[k][l] = x;
    return v;
}

void fftBitReverse(const FftPlan& plan, double* re, double* im) {
    constexpr int L = kFftLanes;
    for (int i = 0; i < plan.n; ++i) {
        const int j = plan.bitReversed[i];
        if (i >= j) continue;
        const Lanes ri = load(re + i * L), ii = load(im + i * L);
        store(re + i * L, load(re + j * L));
        store(im + i * L, load(im + j * L));
        store(re + j * L, ri);
        store(im + j * L, ii);
    }
}

void fftStages(const FftPlan& plan, double* re, double* im, bool inverse) {
    constexpr int L = kFftLanes;
    const int n_ = plan.n;
    // Iterative decimation in time: butterflies a ± w·b, each over the L lanes at once.
    auto butterfly = [&](int a, int b, const Lanes& tr, const Lanes& ti) {
        const Lanes ar = load(re + a * L), ai = load(im + a * L);
        store(re + b * L, ar - tr);
        store(im + b * L, ai - ti);
        store(re + a * L, ar + tr);
        store(im + a * L, ai + ti);
    };
    if (n_ == 2) butterfly(0, 1, load(re + L), load(im + L));
    if (n_ >= 4)
        for (int g = 0; g < n_; g += 4) {
            // Stages 1 and 2 fused; their twiddles are exactly 1 and ∓i (no multiplications).
            double* p = re + g * L;
            double* q = im + g * L;
            const Lanes ar = load(p), ai = load(q), br = load(p + L), bi = load(q + L);
            const Lanes cr = load(p + 2 * L), ci = load(q + 2 * L), dr = load(p + 3 * L), di = load(q + 3 * L);
            const Lanes s0r = ar + br, s0i = ai + bi, s1r = ar - br, s1i = ai - bi;
            const Lanes s2r = cr + dr, s2i = ci + di, s3r = cr - dr, s3i = ci - di;
            // (∓i)·s3: (s3i, −s3r) forward, (−s3i, s3r) inverse.
            const Lanes tr = inverse ? -s3i : s3i, ti = inverse ? s3r : -s3r;
            store(p, s0r + s2r);
            store(q, s0i + s2i);
            store(p + 2 * L, s0r - s2r);
            store(q + 2 * L, s0i - s2i);
            store(p + L, s1r + tr);
            store(q + L, s1i + ti);
            store(p + 3 * L, s1r - tr);
            store(q + 3 * L, s1i - ti);
        }
    // Twiddle ω_{2h}^j = table entry j·n/(2h), conjugated for the inverse.
    auto twiddle = [&](int j, int h, Lanes& wr, Lanes& wi) {
        const std::size_t k = std::size_t(j) * std::size_t(n_ / (2 * h));
        wr = broadcast(plan.cos[k]);
        wi = broadcast(inverse ? -plan.sin[k] : plan.sin[k]);
    };
    auto times = [](const Lanes& wr, const Lanes& wi, Lanes& r, Lanes& i) {
        const Lanes t = wr * r - wi * i;
        i = wr * i + wi * r;
        r = t;
    };
    int h = 4;
    // Stages h and 2h fused: the same butterflies in the same order of operations (so the same
    // values and error bound), one pass over the tile instead of two.
    for (; 4 * h <= n_; h *= 4)
        for (int j = 0; j < h; ++j) {
            Lanes w1r, w1i, w2r, w2i, w3r, w3i;
            twiddle(j, h, w1r, w1i);          // stage h: pairs (j, j+h) and (j+2h, j+3h)
            twiddle(j, 2 * h, w2r, w2i);      // stage 2h: pair (j, j+2h)
            twiddle(j + h, 2 * h, w3r, w3i);  // stage 2h: pair (j+h, j+3h)
            for (int g = 0; g < n_; g += 4 * h) {
                double* p0 = re + (g + j) * L;
                double* q0 = im + (g + j) * L;
                Lanes ar = load(p0), ai = load(q0);
                Lanes br = load(p0 + h * L), bi = load(q0 + h * L);
                Lanes cr = load(p0 + 2 * h * L), ci = load(q0 + 2 * h * L);
                Lanes dr = load(p0 + 3 * h * L), di = load(q0 + 3 * h * L);
                times(w1r, w1i, br, bi);
                times(w1r, w1i, dr, di);
                Lanes a2r = ar + br, a2i = ai + bi, b2r = ar - br, b2i = ai - bi;
                Lanes c2r = cr + dr, c2i = ci + di, d2r = cr - dr, d2i = ci - di;
                times(w2r, w2i, c2r, c2i);
                times(w3r, w3i, d2r, d2i);
                store(p0, a2r + c2r);
                store(q0, a2i + c2i);
                store(p0 + 2 * h * L, a2r - c2r);
                store(q0 + 2 * h * L, a2i - c2i);
                store(p0 + h * L, b2r + d2r);
                store(q0 + h * L, b2i + d2i);
                store(p0 + 3 * h * L, b2r - d2r);
                store(q0 + 3 * h * L, b2i - d2i);
            }
        }
    for (; h < n_; h *= 2)
        for (int j = 0; j < h; ++j) {
            Lanes wr, wi;
            twiddle(j, h, wr, wi);
            for (int g = 0; g < n_; g += 2 * h) {
                Lanes br = load(re + (g + j + h) * L), bi = load(im + (g + j + h) * L);
                times(wr, wi, br, bi);
                butterfly(g + j, g + j + h, br, bi);
            }
        }
}

void fftTransform(const FftPlan& plan, double* re, double* im, bool inverse) {
    fftBitReverse(plan, re, im);
    fftStages(plan, re, im, inverse);
}

void fftForwardPruned(const FftPlan& plan, const double* inRe, const double* inIm, const FftPlan& small, double* outRe,
                      double* outIm, double* scratch, bool bitReversedOutput) {
    constexpr int L = kFftLanes;
    const int n_ = plan.n, m = small.n, r = n_ / m;
    double* sr = scratch;
    double* si = scratch + std::size_t(m) * L;
    for (int j = 0; j < r; ++j) {
        // The twiddled inputs go straight to their bit-reversed rows: the m-point transform then
        // needs no permutation pass (the same values as permuting after).
        for (int i = 0; i < m; ++i) {
            const std::size_t at = std::size_t(small.bitReversed[i]) * L;
            const Lanes xr = load(inRe + i * L), xi = load(inIm + i * L);
            if (j == 0) {  // ω^0 = 1: the product would be x itself
                store(sr + at, xr);
                store(si + at, xi);
                continue;
            }
            // ω_n^k, k = i·j < n: the table holds k < n/2, and ω_n^(k + n/2) = −ω_n^k. n/2 is a
            // power of two: k mod n/2 by a mask (a division per element cost more than its butterfly).
            const int k = i * j, half = n_ / 2;
            const double sign = k < half ? 1.0 : -1.0;
            const Lanes wr = broadcast(sign * plan.cos[k & (half - 1)]);
            const Lanes wi = broadcast(sign * plan.sin[k & (half - 1)]);
            store(sr + at, wr * xr - wi * xi);
            store(si + at, wr * xi + wi * xr);
        }
        fftStages(small, sr, si, false);
        for (int k = 0; k < m; ++k) {
            const std::size_t to = std::size_t(bitReversedOutput ? plan.bitReversed[r * k + j] : r * k + j) * L;
            store(outRe + to, load(sr + k * L));
            store(outIm + to, load(si + k * L));
        }
    }
}

void crossSpectrum(const double* __restrict mr, const double* __restrict mi, const float* __restrict er,
                   const float* __restrict ei, double* __restrict zr, double* __restrict zi, std::size_t n,
                   bool accumulate) {
    if (!accumulate) {
        for (std::size_t i = 0; i < n; ++i) {
            zr[i] = mr[i] * er[i] + mi[i] * ei[i];
            zi[i] = mr[i] * ei[i] - mi[i] * er[i];
        }
    } else {
        for (std::size_t i = 0; i < n; ++i) {
            zr[i] += mr[i] * er[i] + mi[i] * ei[i];
            zi[i] += mr[i] * ei[i] - mi[i] * er[i];
        }
    }
}

void squaredDifferences(const float* plane, std::size_t stride, const float* target, int w, int h, double* sums) {
    double lane[kLanes];
    std::memcpy(lane, sums, sizeof lane);
    for (int y = 0; y < h; ++y) {
        const float* e = plane + std::size_t(y) * stride;
        const float* ty = target + y * w;
        int x = 0;
        for (; x + kLanes <= w; x += kLanes)
            for (int k = 0; k < kLanes; ++k) {
                const double d = double(e[x + k]) - double(ty[x + k]);
                lane[k] += d * d;
            }
        for (int k = 0; x + k < w; ++k) {
            const double d = double(e[x + k]) - double(ty[x + k]);
            lane[k] += d * d;
        }
    }
    std::memcpy(sums, lane, sizeof lane);
}

void hermitianPair(const double* half, const double* halfIm, std::size_t stride, int n1, int rowTiles, int xa, int xb,
                   const int* order, double* re, double* im) {
    constexpr int L = kFftLanes;
    const Lanes h = broadcast(0.5), zero = broadcast(0.0);
    for (int k = 0; k < n1; ++k) {
        const int t = k & (rowTiles - 1), mirrorK = (n1 - k) & (n1 - 1);
        Lanes ar, ai, br = zero, bi = zero;
        if (t == 0 || 2 * t == rowTiles) {  // both rows transformed: the Hermitian part
            const std::size_t row = std::size_t(k) * stride, mirror = std::size_t(mirrorK) * stride;
            ar = h * (load(half + row + xa) + load(half + mirror + xa));
            ai = h * (load(halfIm + row + xa) - load(halfIm + mirror + xa));
            if (xb >= 0) {
                br = h * (load(half + row + xb) + load(half + mirror + xb));
                bi = h * (load(halfIm + row + xb) - load(halfIm + mirror + xb));
            }
        } else {  // row k, or the conjugate of the transformed row −k: already Hermitian
            const bool own = 2 * t < rowTiles;
            const std::size_t row = std::size_t(own ? k : mirrorK) * stride;
            ar = load(half + row + xa);
            ai = own ? load(halfIm + row + xa) : -load(halfIm + row + xa);
            if (xb >= 0) {
                br = load(half + row + xb);
                bi = own ? load(halfIm + row + xb) : -load(halfIm + row + xb);
            }
        }
        const std::size_t to = std::size_t(order ? order[k] : k) * L;
        store(re + to, ar - bi);
        store(im + to, ai + br);
    }
}

void hermitianRows(const double* zr, const double* zi, const double* mr, const double* mi, const int* mirrorRow, int n,
                   bool firstTile, double* hr, double* hi) {
    constexpr int L = kFftLanes;
    const Lanes h = broadcast(0.5);
    for (int r = 0; r < n; ++r) {
        const double* mre = mr + std::size_t(mirrorRow[r]) * L;
        const double* mim = mi + std::size_t(mirrorRow[r]) * L;
        Lanes re, im;
        if (firstTile) {  // the mirror lane (L − l) mod L: one tile of the grid's, no need for speed
            double a[L], b[L];
            for (int l = 0; l < L; ++l) {
                a[l] = mre[(L - l) & (L - 1)];
                b[l] = mim[(L - l) & (L - 1)];
            }
            re = load(a);
            im = load(b);
        } else {  // the mirror lane L − 1 − l
            re = reversed(load(mre));
            im = reversed(load(mim));
        }
        const std::size_t at = std::size_t(r) * L;
        store(hr + at, h * (load(zr + at) + re));
        store(hi + at, h * (load(zi + at) - im));
    }
}

void rawValues(const double* cross, int rows, int lanes, const double* energy, std::size_t energyStride, double t2,
               double scale, double margin, double* out, std::size_t outStride) {
    constexpr int L = kFftLanes;
    constexpr double kUnit = DBL_EPSILON / 2;
    for (int y = 0; y < rows; ++y) {
        const double* cr = cross + std::size_t(y) * L;
        const double* e2 = energy + std::size_t(y) * energyStride;
        double raw[L];
        for (int l = 0; l < L; ++l) {
            const double c = cr[l] * scale;
            const double m = margin + 4 * kUnit * (t2 + std::abs(e2[l]) + 2 * std::abs(c));
            raw[l] = t2 + e2[l] - 2 * c - m;
        }
        std::memcpy(out + std::size_t(y) * outStride, raw, std::size_t(lanes) * sizeof(double));
    }
}

void residueMinima(const double* bound, const std::uint8_t* excluded, std::int64_t n, double* lowest) {
    constexpr std::int64_t K = std::int64_t(kSeedCandidates);
    constexpr double kInf = std::numeric_limits<double>::infinity();
    double low[K];
    std::memcpy(low, lowest, sizeof low);
    std::int64_t i = 0;
    // Whole groups of K with a fixed trip count (vectorised); the exclusion as a select.
    if (excluded)
        for (; i + K <= n; i += K)
            for (std::int64_t k = 0; k < K; ++k) low[k] = std::min(low[k], excluded[i + k] ? kInf : bound[i + k]);
    else
        for (; i + K <= n; i += K)
            for (std::int64_t k = 0; k < K; ++k) low[k] = std::min(low[k], bound[i + k]);
    for (std::int64_t k = 0; i + k < n; ++k)
        low[k] = std::min(low[k], excluded && excluded[i + k] ? kInf : bound[i + k]);
    std::memcpy(lowest, low, sizeof low);
}

// Bit k set where excluded[x0 + k] == 0, k < 8 (excluded not null).
unsigned notExcluded8(const std::uint8_t* excluded, int x0) {
#if defined(__SSE2__)
    const __m128i bytes = _mm_loadl_epi64(reinterpret_cast<const __m128i*>(excluded + x0));
    return unsigned(_mm_movemask_epi8(_mm_cmpeq_epi8(bytes, _mm_setzero_si128()))) & 0xffu;
#else
    unsigned bits = 0;
    for (int k = 0; k < 8; ++k) bits |= unsigned(excluded[x0 + k] == 0) << k;
    return bits;
#endif
}

// The comparisons of gather(): bit k of the result for bound[x0 + k], k < 8.
enum class Test { NotAbove, AtMost };  // !(b > limit) (NaN passes), b <= limit (NaN fails)
template <Test T>
unsigned compare8(const double* bound, int x0, double limit) {
#if defined(__AVX__)
    constexpr int kPredicate = T == Test::NotAbove ? _CMP_NGT_UQ : _CMP_LE_OQ;
    const __m256d l = _mm256_set1_pd(limit);
    const unsigned lo = unsigned(_mm256_movemask_pd(_mm256_cmp_pd(_mm256_loadu_pd(bound + x0), l, kPredicate)));
    const unsigned hi = unsigned(_mm256_movemask_pd(_mm256_cmp_pd(_mm256_loadu_pd(bound + x0 + 4), l, kPredicate)));
    return lo | hi << 4;
#elif defined(__SSE2__)
    const __m128d l = _mm_set1_pd(limit);
    unsigned bits = 0;
    for (int k = 0; k < 8; k += 2) {
        const __m128d b = _mm_loadu_pd(bound + x0 + k);
        const __m128d pass = T == Test::NotAbove ? _mm_cmpngt_pd(b, l) : _mm_cmple_pd(b, l);
        bits |= unsigned(_mm_movemask_pd(pass)) << k;
    }
    return bits;
#else
    unsigned bits = 0;
    for (int k = 0; k < 8; ++k) {
        const double b = bound[x0 + k];
        bits |= unsigned(T == Test::NotAbove ? !(b > limit) : b <= limit) << k;
    }
    return bits;
#endif
}

// The x < n whose bound passes test T against `limit` and that are not excluded (may be null),
// in order, to `out`; returns their count and counts the candidates not excluded. Decisions
// are gathered as a bit mask per 8 candidates (vector compares), and only set bits are visited.
template <Test T>
int gather(const double* bound, const std::uint8_t* excluded, int n, double limit, int* out, int& considered) {
    int count = 0, kept = 0;
    auto emit = [&](int x0, unsigned pass) {
        for (; pass; pass &= pass - 1) out[count++] = x0 + std::countr_zero(pass);
    };
    int x0 = 0;
    for (; x0 + 8 <= n; x0 += 8) {
        const unsigned keep = excluded ? notExcluded8(excluded, x0) : 0xffu;
        kept += std::popcount(keep);
        emit(x0, compare8<T>(bound, x0, limit) & keep);
    }
    unsigned pass = 0;
    for (int k = 0; x0 + k < n; ++k) {
        const double b = bound[x0 + k];
        const bool skip = excluded && excluded[x0 + k];
        kept += !skip;
        pass |= unsigned((T == Test::NotAbove ? !(b > limit) : b <= limit) && !skip) << k;
    }
    emit(x0, pass);
    considered = kept;
    return count;
}

int firstPass(const double* bound, const std::uint8_t* excluded, int n, double factor, double limit, int* alive,
              int& considered) {
    if (factor == 1.0) return gather<Test::NotAbove>(bound, excluded, n, limit, alive, considered);
    // b·factor > limit as b > limit / factor would round differently: scale in chunks.
    constexpr int kChunk = 256;
    int count = 0;
    considered = 0;
    for (int x0 = 0; x0 < n; x0 += kChunk) {
        const int m = std::min(kChunk, n - x0);
        double scaled[kChunk];
        for (int k = 0; k < m; ++k) scaled[k] = bound[x0 + k] * factor;
        int kept = 0;
        const int passed =
            gather<Test::NotAbove>(scaled, excluded ? excluded + x0 : nullptr, m, limit, alive + count, kept);
        for (int k = 0; k < passed; ++k) alive[count + k] += x0;
        count += passed;
        considered += kept;
    }
    return count;
}

int atMost(const double* bound, const std::uint8_t* excluded, int n, double cutoff, int* out) {
    int considered = 0;
    return gather<Test::AtMost>(bound, excluded, n, cutoff, out, considered);
}

}  // namespace

extern const SearchKernels kSearchKernels{fftTransform,  fftStages,          fftBitReverse, fftForwardPruned,
                                          crossSpectrum, squaredDifferences, hermitianRows, hermitianPair,
                                          rawValues,     residueMinima,      firstPass,     atMost};

}  // namespace ptm::detail::PTMKIT_SIMD_NS
