// SPDX-License-Identifier: Apache-2.0
// The HSH fitter's solves of a run of pixels and quantisation of four pixels at once, compiled once per SIMD level
// (simd/simd.hpp; rti/hsh_kernels.hpp): 4 double lanes (one AVX register, two SSE ones), no FMA
// contraction, so every level computes what the scalar path of hsh_fit.cpp computes.

#include <algorithm>
#include <cstdint>

#include "rti/hsh_kernels.hpp"

namespace ptm::detail::PTMKIT_SIMD_NS {
namespace {

typedef double v4 __attribute__((vector_size(32)));
typedef long long m4 __attribute__((vector_size(32)));  // lane masks
typedef float f4 __attribute__((vector_size(16)));
typedef int i4 __attribute__((vector_size(16)));

// Byte k's value on term t's grid, four lanes: the float arithmetic of the reader (and of the
// fitter's table), so the same values.
inline v4 gridValue(const HshGrid& grid, int t, v4 k) {
    const f4 kf = __builtin_convertvector(__builtin_convertvector(k, i4), f4);
    return __builtin_convertvector(kf / 255.0f * grid.scale[t] + grid.floatBias[t], v4);
}

template <int T>
void quantise4Fixed(const HshGrid& grid, const double* const* b, const double* const* c, std::uint8_t* const* bytes,
                    double* errors) {
    const double* g = grid.gram;
    const v4 zero = {0, 0, 0, 0}, one = zero + 1;
    for (int q = 0; q < 4; ++q) errors[q] = 0;
    for (int band = 0; band < 3; ++band) {
        v4 byte[T], rounded[T], x[T], r[T], bb[T];
        for (int t = 0; t < T; ++t) {
            const int i = band * T + t;
            const v4 ct = {c[0][i], c[1][i], c[2][i], c[3][i]};
            bb[t] = v4{b[0][i], b[1][i], b[2][i], b[3][i]};
            // The nearest byte, halves up (v + 0.5 ≥ 0.5: truncation is the floor).
            v4 v = (ct - grid.bias[t]) * grid.perUnit[t];
            v = v < 0 ? zero : v > 255 ? zero + 255 : v;
            byte[t] = __builtin_convertvector(__builtin_convertvector(v + 0.5, i4), v4);
            x[t] = gridValue(grid, t, byte[t]);
            rounded[t] = byte[t];
        }
        for (int i = 0; i < T; ++i) {  // r = G·x − b, the half-gradient
            v4 s = zero;
            for (int j = 0; j < T; ++j) s += g[i * T + j] * x[j];
            r[i] = s - bb[i];
        }
        for (int sweep = 0; sweep < 2; ++sweep) {
            m4 moved = {0, 0, 0, 0};
            for (int t = 0; t < T; ++t) {
                if (!(grid.perUnit[t] > 0)) continue;
                // Only the step against the gradient can lower the error (G's diagonal is ≥ 0).
                const v4 nb = byte[t] + (r[t] > 0 ? -one : one);
                const m4 valid = (nb >= 0) & (nb <= 255) & (nb - rounded[t] <= 1) & (rounded[t] - nb <= 1);
                const v4 index = nb < 0 ? zero : nb > 255 ? zero + 255 : nb;  // on the grid, used where valid
                v4 d = gridValue(grid, t, index) - x[t];
                const m4 take = valid & (2 * d * r[t] + d * d * g[t * T + t] < 0);
                if (!(take[0] | take[1] | take[2] | take[3])) continue;
                d = take ? d : zero;
                byte[t] = take ? nb : byte[t];
                x[t] += d;
                for (int k = 0; k < T; ++k) r[k] += d * g[k * T + t];
                moved |= take;
            }
            // A lane that stopped sweeps on without moving until all have: its result is the same.
            if (!(moved[0] | moved[1] | moved[2] | moved[3])) break;
        }
        for (int q = 0; q < 4; ++q) {
            double e = 0;  // xᵀGx − 2xᵀb with r = Gx − b
            for (int t = 0; t < T; ++t) e += x[t][q] * (r[t][q] - bb[t][q]);
            errors[q] += e;
            if (bytes[q])
                for (int t = 0; t < T; ++t) bytes[q][band * T + t] = std::uint8_t(byte[t][q]);
        }
    }
}

void quantise4(const HshGrid& grid, const double* const* b, const double* const* c, std::uint8_t* const* bytes,
               double* errors) {
    if (grid.terms == 9)
        quantise4Fixed<9>(grid, b, c, bytes, errors);
    else
        quantise4Fixed<4>(grid, b, c, bytes, errors);
}

void solveRun(const HshSolveRun& run) {
    const int T = run.terms, count = run.count;
    double u[9][kHshRun], b[9][kHshRun], x[9][kHshRun];
    for (int k = 0; k < T; ++k)
        for (int q = 0; q < count; ++q) u[k][q] = run.planes[k][q] * run.unit;
    for (int t = 0; t < T; ++t) {  // b = L·u
        for (int q = 0; q < count; ++q) b[t][q] = 0;
        for (int k = 0; k <= t; ++k) {
            const double l = run.cholesky[t * T + k];
            for (int q = 0; q < count; ++q) b[t][q] += l * u[k][q];
        }
    }
    for (int i = 0; i < T; ++i)
        for (int q = 0; q < count; ++q) x[i][q] = 0;
    for (int j = 0; j < T; ++j)  // x = M·b, column by column as MatK::applyFixed
        for (int i = 0; i < T; ++i) {
            const double m = run.inverse[j * T + i];
            for (int q = 0; q < count; ++q) x[i][q] += m * b[j][q];
        }
    for (int q = 0; q < count; ++q)
        for (int t = 0; t < T; ++t) {
            run.b[std::size_t(q) * run.bStride + std::size_t(t)] = b[t][q];
            run.c[std::size_t(q) * run.cStride + std::size_t(t)] = x[t][q];
        }
}

}  // namespace

extern const HshKernels kHshKernels{solveRun, quantise4};

}  // namespace ptm::detail::PTMKIT_SIMD_NS
