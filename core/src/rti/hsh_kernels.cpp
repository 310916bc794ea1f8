// SPDX-License-Identifier: Apache-2.0
// The HSH fitter's kernels (rti/hsh_kernels.hpp), compiled once per SIMD level (simd/simd.hpp):
// 4 double lanes (one AVX register, two SSE ones), no FMA contraction, so every level computes
// what the scalar path of hsh_fit.cpp computes.

#include <algorithm>
#include <cstdint>

#ifdef __AVX__
#include <immintrin.h>
#endif

#include "rti/hsh_kernels.hpp"

namespace ptm::detail::PTMKIT_SIMD_NS {
namespace {

typedef double v4 __attribute__((vector_size(32)));
typedef long long m4 __attribute__((vector_size(32)));  // lane masks
typedef float f4 __attribute__((vector_size(16)));
typedef int i4 __attribute__((vector_size(16)));

// Whether any lane of a mask is set (one test instruction where AVX has it).
inline bool anyLane(m4 m) {
#ifdef __AVX__
    const __m256i bits = __m256i(m);
    return !_mm256_testz_si256(bits, bits);
#else
    return (m[0] | m[1]) | (m[2] | m[3]);
#endif
}

// k / 255 in float for a byte k, as the reader computes it, without a division: the double
// product rounded to float is the correctly rounded quotient for every byte (checked below, at
// compile time), so the values are the same.
constexpr double kPerByte = 1.0 / 255.0;
constexpr bool byteFractionsExact() {
    for (int k = 0; k < 256; ++k)
        if (float(double(k) * kPerByte) != float(k) / 255.0f) return false;
    return true;
}
static_assert(byteFractionsExact(), "k/255 from a double product must equal the float quotient");

// Byte k's value on term t's grid, four lanes: the float arithmetic of the reader (and of the
// fitter's table), so the same values.
inline v4 gridValue(const HshGrid& grid, int t, v4 k) {
    const f4 fraction = __builtin_convertvector(k * kPerByte, f4);
    return __builtin_convertvector(fraction * grid.scale[t] + grid.floatBias[t], v4);
}

// Four pixels (one group of lanes) of one band: their state during the descent. A byte stays
// within one step of its rounding (offset −1, 0 or +1), so the grid values it can take are read
// once, up front, and each lane keeps the value a step down and a step up would reach (NaN where
// that step is not allowed: off the grid or two steps from the rounding, so its test fails). The
// sweeps' dependency chain (gradient → step → gradient) then holds no conversion or division.
template <int T>
struct BandLanes {
    v4 rounded[T], offset[T], x[T], r[T], bb[T];
    v4 at[T], below[T], above[T];  // values of rounded, rounded − 1 and rounded + 1 (or NaN)
    v4 down[T], up[T];             // the values a step down and up would reach from the offset
    m4 moved;
};

constexpr double kNotAllowed = __builtin_nan("");

// A group's start from its lanes' coefficients c and sums b of the band, term by term (its
// gradient follows in quantiseBand, for all groups at once).
template <int T>
void startBand(const HshGrid& grid, const v4* c, const v4* b, BandLanes<T>& s) {
    const v4 zero = {0, 0, 0, 0}, one = zero + 1, none = zero + kNotAllowed;
    for (int t = 0; t < T; ++t) {
        s.bb[t] = b[t];
        // The nearest byte, halves up (v + 0.5 ≥ 0.5: truncation is the floor).
        v4 v = (c[t] - grid.bias[t]) * grid.perUnit[t];
        v = v < 0 ? zero : v > 255 ? zero + 255 : v;
        const v4 k = __builtin_convertvector(__builtin_convertvector(v + 0.5, i4), v4);
        s.rounded[t] = k;
        s.offset[t] = zero;
        s.x[t] = s.at[t] = gridValue(grid, t, k);
        s.below[t] = k > 0 ? gridValue(grid, t, k - one) : none;
        s.above[t] = k < 255 ? gridValue(grid, t, k + one) : none;
        s.down[t] = s.below[t], s.up[t] = s.above[t];
    }
}

// One coordinate step of term t for a group: the step against the gradient where it is allowed
// and lowers the error.
template <int T>
inline void stepTerm(const HshGrid& grid, int t, BandLanes<T>& s) {
    const double* g = grid.gram;
    const v4 zero = {0, 0, 0, 0}, one = zero + 1, none = zero + kNotAllowed;
    const m4 downward = s.r[t] > 0;
    v4 d = (downward ? s.down[t] : s.up[t]) - s.x[t];
    const m4 take = 2 * d * s.r[t] + d * d * g[t * T + t] < 0;  // false for NaN
    if (!anyLane(take)) return;
    d = take ? d : zero;
    const v4 o = s.offset[t] + (take ? (downward ? -one : one) : zero);
    s.offset[t] = o;
    s.down[t] = o > 0 ? s.at[t] : o < 0 ? none : s.below[t];
    s.up[t] = o < 0 ? s.at[t] : o > 0 ? none : s.above[t];
    s.x[t] += d;
    for (int k = 0; k < T; ++k) s.r[k] += d * g[k * T + t];
    s.moved |= take;
}

// Adds the band's error, xᵀGx − 2xᵀb with r = Gx − b, to each lane's and stores the bytes.
template <int T>
void finishBand(int band, const BandLanes<T>& s, std::uint8_t* const* bytes, v4& errors) {
    v4 e = {0, 0, 0, 0};
    for (int t = 0; t < T; ++t) e += s.x[t] * (s.r[t] - s.bb[t]);
    errors += e;
    for (int q = 0; q < 4; ++q)
        if (bytes[q])
            for (int t = 0; t < T; ++t) bytes[q][band * T + t] = std::uint8_t(s.rounded[t][q] + s.offset[t][q]);
}

// kGroups groups of four pixels side by side: their descents are independent chains, so the
// core overlaps them (one group alone waits on each step's latency).
constexpr int kGroups = kHshQuantiseLanes / 4;

// One band of kGroups groups: started from their lanes' coefficients and sums (cb(k, c, b)
// fills group k's), descended, their errors added to sums[k] and their bytes stored.
template <int T, typename LoadGroup>
void quantiseBand(const HshGrid& grid, int band, LoadGroup cb, std::uint8_t* const* bytes, v4* sums) {
    BandLanes<T> s[kGroups];
    for (int k = 0; k < kGroups; ++k) {
        v4 c[T], b[T];
        cb(k, c, b);
        startBand<T>(grid, c, b, s[k]);
    }
    for (int i = 0; i < T; ++i) {  // r = G·x − b, the half-gradient; each entry of G serves every group
        v4 sum[kGroups] = {};
        for (int j = 0; j < T; ++j) {
            const double g = grid.gram[i * T + j];
            for (int k = 0; k < kGroups; ++k) sum[k] += g * s[k].x[j];
        }
        for (int k = 0; k < kGroups; ++k) s[k].r[i] = sum[k] - s[k].bb[i];
    }
    // A group none of whose lanes moved in a sweep is done: the next sweep would find the
    // same state and move nothing.
    bool sweeping[kGroups];
    for (bool& on : sweeping) on = true;
    for (int sweep = 0; sweep < 2; ++sweep) {
        for (auto& group : s) group.moved = m4{0, 0, 0, 0};
        for (int t = 0; t < T; ++t) {
            if (!(grid.perUnit[t] > 0)) continue;
            for (int k = 0; k < kGroups; ++k)
                if (sweeping[k]) stepTerm<T>(grid, t, s[k]);
        }
        bool any = false;
        for (int k = 0; k < kGroups; ++k) {
            sweeping[k] = sweeping[k] && anyLane(s[k].moved);
            any = any || sweeping[k];
        }
        if (!any) break;
    }
    for (int k = 0; k < kGroups; ++k) finishBand<T>(band, s[k], bytes + 4 * k, sums[k]);
}

template <int T>
void quantiseFixed(const HshGrid& grid, const double* const* b, const double* const* c, std::uint8_t* const* bytes,
                   double* errors) {
    v4 sums[kGroups] = {};
    for (int band = 0; band < 3; ++band)
        quantiseBand<T>(
            grid, band,
            [&](int k, v4* ct, v4* bt) {
                const double* const* cg = c + 4 * k;
                const double* const* bg = b + 4 * k;
                for (int t = 0; t < T; ++t) {
                    const int i = band * T + t;
                    ct[t] = v4{cg[0][i], cg[1][i], cg[2][i], cg[3][i]};
                    bt[t] = v4{bg[0][i], bg[1][i], bg[2][i], bg[3][i]};
                }
            },
            bytes, sums);
    for (int k = 0; k < kGroups; ++k)
        for (int q = 0; q < 4; ++q) errors[4 * k + q] = sums[k][q];
}

void quantiseLanes(const HshGrid& grid, const double* const* b, const double* const* c, std::uint8_t* const* bytes,
                   double* errors) {
    if (grid.terms == 9)
        quantiseFixed<9>(grid, b, c, bytes, errors);
    else
        quantiseFixed<4>(grid, b, c, bytes, errors);
}

// b = L·u and x = M·b (MatK::applyFixed's order) for lanes [0, padded), padded a multiple of 8,
// with AVX eight at a time with every term in registers; each sum in the order of the per-pixel
// code.
template <int T>
void solveLanes(const HshSolveRun& run, const double (&u)[9][kHshRun], int padded, double (&b)[9][kHshRun],
                double (&x)[9][kHshRun]) {
    const double* l = run.cholesky;
    const double* m = run.inverse;
#ifdef __AVX__
    // Two groups of four lanes per pass: each broadcast coefficient serves both.
    constexpr int G = 2;
    for (int q0 = 0; q0 < padded; q0 += 4 * G) {
        v4 uq[G][T], bq[G][T];
        for (int g = 0; g < G; ++g)
            for (int k = 0; k < T; ++k) __builtin_memcpy(&uq[g][k], &u[k][q0 + 4 * g], sizeof(v4));
        for (int t = 0; t < T; ++t) {
            v4 sum[G] = {};
            for (int k = 0; k <= t; ++k) {
                const double lk = l[t * T + k];
                for (int g = 0; g < G; ++g) sum[g] += lk * uq[g][k];
            }
            for (int g = 0; g < G; ++g) {
                bq[g][t] = sum[g];
                __builtin_memcpy(&b[t][q0 + 4 * g], &sum[g], sizeof(v4));
            }
        }
        for (int i = 0; i < T; ++i) {
            v4 sum[G] = {};
            for (int j = 0; j < T; ++j) {
                const double mj = m[j * T + i];
                for (int g = 0; g < G; ++g) sum[g] += mj * bq[g][j];
            }
            for (int g = 0; g < G; ++g) __builtin_memcpy(&x[i][q0 + 4 * g], &sum[g], sizeof(v4));
        }
    }
#else
    // Without AVX a v4 is two registers and held terms spill: plane by plane over the lanes.
    for (int t = 0; t < T; ++t) {
        for (int q = 0; q < padded; ++q) b[t][q] = 0;
        for (int k = 0; k <= t; ++k)
            for (int q = 0; q < padded; ++q) b[t][q] += l[t * T + k] * u[k][q];
    }
    for (int i = 0; i < T; ++i)
        for (int q = 0; q < padded; ++q) x[i][q] = 0;
    for (int j = 0; j < T; ++j)
        for (int i = 0; i < T; ++i)
            for (int q = 0; q < padded; ++q) x[i][q] += m[j * T + i] * b[j][q];
#endif
}

// The run's b = L·u and c = M·b, plane by plane (b[t][q], x[t][q]), and its step moment if asked.
void solvePlanar(const HshSolveRun& run, double (&b)[9][kHshRun], double (&x)[9][kHshRun]) {
    const int T = run.terms, count = run.count;
    double u[9][kHshRun];
    for (int k = 0; k < T; ++k) {
        // A band's terms are 4 or 9 planes read side by side, more streams than the hardware
        // prefetcher follows: ask for the runs ahead.
        for (int ahead = 2 * kHshRun; ahead < 4 * kHshRun; ahead += 32) __builtin_prefetch(run.planes[k] + ahead);
        for (int q = 0; q < count; ++q) u[k][q] = run.planes[k][q] * run.unit;
    }
    if (run.stepMoments) {
        // Whole numbers (products below 2³⁰), so the lanes' sums are exact in any order.
        alignas(32) double w[9][kHshRun];
        const int padded = (count + 3) & ~3;
        for (int k = 0; k < T; ++k) {
            for (int q = 0; q < count; ++q) w[k][q] = run.planes[k][q];
            for (int q = count; q < padded; ++q) w[k][q] = 0;
        }
        for (int i = 0; i < T; ++i)
            for (int j = i; j < T; ++j) {
                v4 sum = {0, 0, 0, 0};
                for (int q = 0; q < padded; q += 4) {
                    v4 a, b;
                    __builtin_memcpy(&a, &w[i][q], sizeof a);
                    __builtin_memcpy(&b, &w[j][q], sizeof b);
                    sum += a * b;
                }
                run.stepMoments[i * T + j] += (sum[0] + sum[1]) + (sum[2] + sum[3]);
            }
    }
    const int padded = (count + 7) & ~7;  // whole pairs of groups for solveLanes
    for (int k = 0; k < T; ++k)
        for (int q = count; q < padded; ++q) u[k][q] = 0;
    if (T == 9)
        solveLanes<9>(run, u, padded, b, x);
    else
        solveLanes<4>(run, u, padded, b, x);
}

void solveRun(const HshSolveRun& run) {
    const int T = run.terms, count = run.count;
    double b[9][kHshRun], x[9][kHshRun];
    solvePlanar(run, b, x);
    for (int q = 0; q < count; ++q)
        for (int t = 0; t < T; ++t) run.c[std::size_t(q) * run.cStride + std::size_t(t)] = x[t][q];
    if (run.b)
        for (int q = 0; q < count; ++q)
            for (int t = 0; t < T; ++t) run.b[std::size_t(q) * run.bStride + std::size_t(t)] = b[t][q];
}

// The run solved and quantised without leaving the kernel: groups load their lanes straight from
// the planes (padded with zeros to whole groups, whose bytes are not stored).
template <int T>
void solveQuantiseFixed(const HshSolveRun& run, const HshGrid& grid, int band, std::uint8_t* bytes,
                        std::size_t byteStride, double* errors) {
    alignas(32) double b[9][kHshRun], x[9][kHshRun];
    solvePlanar(run, b, x);
    const int count = run.count, padded = (count + kHshQuantiseLanes - 1) / kHshQuantiseLanes * kHshQuantiseLanes;
    for (int t = 0; t < T; ++t)
        for (int q = count; q < padded; ++q) b[t][q] = x[t][q] = 0;
    for (int q0 = 0; q0 < padded; q0 += kHshQuantiseLanes) {
        std::uint8_t* out[kHshQuantiseLanes];
        for (int q = 0; q < kHshQuantiseLanes; ++q)
            out[q] = q0 + q < count ? bytes + std::size_t(q0 + q) * byteStride : nullptr;
        v4 sums[kGroups];
        __builtin_memcpy(sums, errors + q0, sizeof sums);
        quantiseBand<T>(
            grid, band,
            [&](int k, v4* ct, v4* bt) {
                for (int t = 0; t < T; ++t) {
                    __builtin_memcpy(&ct[t], &x[t][q0 + 4 * k], sizeof(v4));
                    __builtin_memcpy(&bt[t], &b[t][q0 + 4 * k], sizeof(v4));
                }
            },
            out, sums);
        __builtin_memcpy(errors + q0, sums, sizeof sums);
    }
}

void solveQuantiseRun(const HshSolveRun& run, const HshGrid& grid, int band, std::uint8_t* bytes,
                      std::size_t byteStride, double* errors) {
    if (grid.terms == 9)
        solveQuantiseFixed<9>(run, grid, band, bytes, byteStride, errors);
    else
        solveQuantiseFixed<4>(run, grid, band, bytes, byteStride, errors);
}

// toStep of 8 lanes (the same operations: clamp, add the signed half, truncate).
template <int Stride>
void toStepsStrided(const float* __restrict in, int count, std::int16_t* __restrict out) {
    typedef float f8 __attribute__((vector_size(32)));
    typedef std::int32_t i8 __attribute__((vector_size(32)));
    typedef std::int16_t s8 __attribute__((vector_size(16)));
    const f8 lo = f8{} - 32767.0f, hi = f8{} + 32767.0f;
    const i8 sign = i8{} + std::int32_t(0x80000000u), half = (i8)(f8{} + 0.5f);
    int q = 0;
    for (; q + 8 <= count; q += 8) {
        f8 v;
        if constexpr (Stride == 1)
            __builtin_memcpy(&v, in + q, sizeof v);
        else
            for (int l = 0; l < 8; ++l) v[l] = in[(q + l) * Stride];
        v = v < lo ? lo : v;
        v = v > hi ? hi : v;
        const f8 signedHalf = (f8)(((i8)v & sign) | half);
        const s8 steps = __builtin_convertvector(__builtin_convertvector(v + signedHalf, i8), s8);
        __builtin_memcpy(out + q, &steps, sizeof steps);
    }
    for (; q < count; ++q) out[q] = toStep(in[q * Stride]);
}

void toSteps(const float* in, int stride, int count, std::int16_t* out) {
    if (stride == 1) return toStepsStrided<1>(in, count, out);
    if (stride == 3) return toStepsStrided<3>(in, count, out);
    for (int q = 0; q < count; ++q) out[q] = toStep(in[q * stride]);
}

bool tailTest(const double* values, const float* below, const float* above, std::size_t count, std::uint32_t* atLow,
              std::uint32_t* atHigh) {
    bool any = false;
    for (std::size_t j = 0; j < count; ++j) {
        const float f = float(values[j]);
        any |= (f < below[j]) | (f > above[j]) | (f != f);
        atLow[j] += f == below[j];
        atHigh[j] += f == above[j];
    }
    return any;
}

// Lanes l < 4 of a mask as bits l.
inline std::uint64_t laneBits(i4 m) { return std::uint64_t((m[0] & 1) | (m[1] & 2) | (m[2] & 4) | (m[3] & 8)); }

static_assert(kHshRun <= 64, "solveTailsRun marks a run's pixels in 64 bits");
static_assert(kHshRun % 8 == 0, "solveLanes pads a run to whole pairs of groups");

std::uint64_t solveTailsRun(const HshSolveRun& run, const float* below, const float* above, std::uint32_t* atLow,
                            std::uint32_t* atHigh, double* c) {
    alignas(32) double b[9][kHshRun], x[9][kHshRun];
    solvePlanar(run, b, x);
    const int count = run.count, whole = count & ~3;
    std::uint64_t beyond = 0;
    for (int t = 0; t < run.terms; ++t) {
        const f4 lo = f4{} + below[t], hi = f4{} + above[t];
        i4 equalLow = {0, 0, 0, 0}, equalHigh = {0, 0, 0, 0};  // minus the counts, per lane
        for (int q = 0; q < whole; q += 4) {
            v4 v;
            __builtin_memcpy(&v, &x[t][q], sizeof v);
            const f4 f = __builtin_convertvector(v, f4);
            beyond |= laneBits((f < lo) | (f > hi) | (f != f)) << q;
            equalLow += f == lo, equalHigh += f == hi;
        }
        std::uint32_t nLow = std::uint32_t(-(equalLow[0] + equalLow[1] + equalLow[2] + equalLow[3]));
        std::uint32_t nHigh = std::uint32_t(-(equalHigh[0] + equalHigh[1] + equalHigh[2] + equalHigh[3]));
        for (int q = whole; q < count; ++q) {
            const float f = float(x[t][q]);
            if (f < below[t] || f > above[t] || f != f) beyond |= std::uint64_t(1) << q;
            nLow += f == below[t], nHigh += f == above[t];
        }
        atLow[t] += nLow, atHigh[t] += nHigh;
        __builtin_memcpy(c + std::size_t(t) * kHshRun, x[t], std::size_t(count) * sizeof(double));
    }
    return beyond;
}

}  // namespace

extern const HshKernels kHshKernels{solveRun, quantiseLanes, solveQuantiseRun, toSteps, tailTest, solveTailsRun};

}  // namespace ptm::detail::PTMKIT_SIMD_NS
