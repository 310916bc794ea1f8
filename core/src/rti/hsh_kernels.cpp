// SPDX-License-Identifier: Apache-2.0
// The HSH fitter's quantisation of four pixels at once, compiled once per SIMD level
// (simd/simd.hpp; rti/hsh_kernels.hpp): 4 double lanes (one AVX register, two SSE ones), no FMA
// contraction, so every level computes what the scalar path of hsh_fit.cpp computes.

#include <algorithm>
#include <cstdint>

#include "rti/hsh_kernels.hpp"

namespace ptm::detail::PTMKIT_SIMD_NS {
namespace {

typedef double v4 __attribute__((vector_size(32)));
typedef long long m4 __attribute__((vector_size(32)));  // lane masks

template <int T>
void quantise4Fixed(const HshGrid& grid, const double* const* b, const double* const* c, std::uint8_t* const* bytes,
                    double* errors) {
    const double* g = grid.gram;
    const v4 zero = {0, 0, 0, 0}, one = zero + 1;
    for (int q = 0; q < 4; ++q) errors[q] = 0;
    for (int band = 0; band < 3; ++band) {
        v4 byte[T], rounded[T], x[T], r[T], bb[T];
        for (int t = 0; t < T; ++t) {
            const double* value = grid.value + 256 * t;
            for (int q = 0; q < 4; ++q) {
                // The nearest byte, halves up.
                const double v = std::clamp((c[q][band * T + t] - grid.bias[t]) * grid.perUnit[t], 0.0, 255.0);
                const int k = int(v + 0.5);
                byte[t][q] = k, x[t][q] = value[k];
                bb[t][q] = b[q][band * T + t];
            }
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
                const double* value = grid.value + 256 * t;
                const v4 index = nb < 0 ? zero : nb > 255 ? zero + 255 : nb;  // in the table, used where valid
                v4 d;
                for (int q = 0; q < 4; ++q) d[q] = value[int(index[q])];
                d -= x[t];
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

}  // namespace

extern const HshKernels kHshKernels{quantise4};

}  // namespace ptm::detail::PTMKIT_SIMD_NS
