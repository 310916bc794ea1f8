// The fit's hot loops, compiled once per SIMD level (simd/simd.hpp; fit/accumulate.hpp): the
// accumulation and the 8-pixel LRGB solve. Built without FMA contraction, so every level rounds
// alike: the sums, and the fit, are identical at every level.

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <type_traits>

#ifdef __AVX2__
#include <immintrin.h>
#endif

#include "fit/accumulate.hpp"
#include "fit/fit_detail.hpp"

namespace ptm::detail::PTMKIT_SIMD_NS {
namespace {

// 8 floats: the accumulators of the hot loop live in registers as these (GCC/Clang vector
// extension; compiles to AVX/SSE/NEON or scalar code as the level allows).
typedef float v8 __attribute__((vector_size(32)));

v8 load8(const float* p) {
    v8 v;
    std::memcpy(&v, p, sizeof v);
    return v;
}

// 8 consecutive samples as floats (integers converted as they are, unscaled).
template <typename T>
v8 load8As(const T* p) {
    if constexpr (std::is_same_v<T, float>) {
        return load8(p);
#ifdef __AVX2__
    } else if constexpr (std::is_same_v<T, std::uint8_t>) {
        // GCC scalarises the generic u8 -> float conversion below; zero-extend + convert instead.
        return v8(_mm256_cvtepi32_ps(_mm256_cvtepu8_epi32(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(p)))));
    } else if constexpr (std::is_same_v<T, std::uint16_t>) {
        return v8(_mm256_cvtepi32_ps(_mm256_cvtepu16_epi32(_mm_loadu_si128(reinterpret_cast<const __m128i*>(p)))));
#endif
    } else {
        // Through int32, which both convert to/from exactly (u8/u16 values fit).
        typedef std::int32_t i8 __attribute__((vector_size(32)));
        typedef T raw8 __attribute__((vector_size(8 * sizeof(T))));
        raw8 r;
        std::memcpy(&r, p, sizeof r);
        return __builtin_convertvector(__builtin_convertvector(r, i8), v8);
    }
}

// The hot loop. The weights of photo i do not depend on the channel, so the 6 sums
// acc[k·kValues + j] = Σ_i w[6i + k]·src[i][j] run straight over the photos' samples as they are
// stored (RGBRGB… or planar scratch), converting to float on the fly: 6 FMAs per sample value,
// 16 values × 6 sums in registers while all N photos stream through. values ≤ kValues.
// src[i] = the bytes of photo i's first sample of the block, holding samples of type T.
template <typename T>
void accumulate(const std::uint8_t* const* src, int n, const float* w, int values, float* acc) {
    auto at = [src](int i) { return reinterpret_cast<const T*>(src[i]); };
    auto step = [&](int j, auto load) {
        v8 a[6][2] = {};
        for (int i = 0; i < n; ++i) {
            const v8 s0 = load(i, j), s1 = load(i, j + 8);
            const float* wi = w + 6 * i;
            for (int k = 0; k < 6; ++k) {
                a[k][0] += wi[k] * s0;
                a[k][1] += wi[k] * s1;
            }
        }
        for (int k = 0; k < 6; ++k) {
            std::memcpy(acc + k * kValues + j, &a[k][0], sizeof(v8));
            std::memcpy(acc + k * kValues + j + 8, &a[k][1], sizeof(v8));
        }
    };
    int j = 0;
    for (; j + 16 <= values; j += 16) step(j, [&](int i, int q) { return load8As(at(i) + q); });
    if (j < values) {
        // Tail of a row: zero-padded copies (the stores stay inside acc: kValues is a multiple of 16).
        const int left = values - j;
        step(j, [&](int i, int q) {
            T t[8] = {};
            const int m = std::max(0, std::min(8, left - (q - j)));
            std::memcpy(t, at(i) + q, std::size_t(m) * sizeof(T));
            return load8As(t);
        });
    }
}

void lrgbSolve8(const float* r, const float* meanRow, const Floats8 f[3][6], Floats8 out[9]) {
    lrgbSolve<Floats8>(r, meanRow, f, out);
}

}  // namespace

extern const AccumulateKernels kAccumulateKernels{accumulate<std::uint8_t>, accumulate<std::uint16_t>,
                                                  accumulate<float>, lrgbSolve8};

}  // namespace ptm::detail::PTMKIT_SIMD_NS
