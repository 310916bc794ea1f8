// SPDX-License-Identifier: Apache-2.0
// The writers' per-value passes, compiled once per SIMD level (simd/simd.hpp;
// format/quantise_kernels.hpp). Each pass works on blocks of 8 values held in GCC/Clang vector
// extensions (SSE, AVX or AVX-512 code as the level allows) with a scalar tail that rounds the
// same way; sums keep 8 lane accumulators added in one fixed order, so every level gives the same
// result.

#include <algorithm>
#include <cmath>
#include <cstring>
#include <initializer_list>

#if defined(__SSE4_1__)
#include <immintrin.h>
#endif

#include "format/quantise_kernels.hpp"
#include "ptm/model.hpp"

namespace ptm::detail::PTMKIT_SIMD_NS {
namespace {

constexpr std::size_t kLanes = 8;
typedef float Floats __attribute__((vector_size(kLanes * sizeof(float))));
typedef double Doubles __attribute__((vector_size(kLanes * sizeof(double))));
typedef std::int32_t Ints __attribute__((vector_size(kLanes * sizeof(std::int32_t))));
typedef std::int64_t Masks __attribute__((vector_size(kLanes * sizeof(double))));
typedef std::int32_t FloatMasks __attribute__((vector_size(kLanes * sizeof(float))));
typedef std::uint8_t Bytes __attribute__((vector_size(kLanes)));

Floats loadFloats(const float* p) {
    Floats v;
    std::memcpy(&v, p, sizeof v);
    return v;
}

Doubles loadAsDoubles(const float* p) { return __builtin_convertvector(loadFloats(p), Doubles); }

[[maybe_unused]] Doubles broadcast(double x) { return Doubles{} + x; }

// std::clamp(v, lo, hi) lane by lane, with its comparisons (so NaN passes through alike). GCC
// splits `v < l ? l : v` on 8 doubles into scalar compares below AVX-512; the native compares and
// blends do the same per lane (an ordered compare is false for NaN, which then stays).
Doubles clampLanes(Doubles v, double lo, double hi) {
#if defined(__AVX__) && !defined(__AVX512F__)
    __m256d half[2];
    std::memcpy(half, &v, sizeof v);
    const __m256d l = _mm256_set1_pd(lo), h = _mm256_set1_pd(hi);
    for (__m256d& x : half) {
        x = _mm256_blendv_pd(x, l, _mm256_cmp_pd(x, l, _CMP_LT_OQ));
        x = _mm256_blendv_pd(x, h, _mm256_cmp_pd(h, x, _CMP_LT_OQ));
    }
    std::memcpy(&v, half, sizeof v);
    return v;
#elif defined(__SSE4_1__) && !defined(__AVX512F__)
    __m128d quarter[4];
    std::memcpy(quarter, &v, sizeof v);
    const __m128d l = _mm_set1_pd(lo), h = _mm_set1_pd(hi);
    for (__m128d& x : quarter) {
        x = _mm_blendv_pd(x, l, _mm_cmplt_pd(x, l));
        x = _mm_blendv_pd(x, h, _mm_cmplt_pd(h, x));
    }
    std::memcpy(&v, quarter, sizeof v);
    return v;
#else
    const Doubles l = broadcast(lo), h = broadcast(hi);
    v = v < l ? l : v;
    return h < v ? h : v;
#endif
}

// Adds the 8 lanes in a fixed order.
double laneSum(Doubles acc) {
    return ((acc[0] + acc[1]) + (acc[2] + acc[3])) + ((acc[4] + acc[5]) + (acc[6] + acc[7]));
}

// The writer's byte for x (file units after factor/offset): int(clamp(x·factor + offset) + 0.5).
int byteOf(float x, double factor, double offset) {
    return int(std::clamp(double(x) * factor + offset, 0.0, 255.0) + 0.5);
}
Ints bytesOf(const float* x, double factor, double offset) {
    return __builtin_convertvector(clampLanes(loadAsDoubles(x) * factor + offset, 0.0, 255.0) + 0.5, Ints);
}

// units::coeffFromByte lane by lane: float(byte − bias) · scale · (1/255), in float.
Doubles decodedLanes(Ints bytes, float scale, int bias) {
    const Floats decoded = __builtin_convertvector(bytes - bias, Floats) * scale * (1.0f / 255.0f);
    return __builtin_convertvector(decoded, Doubles);
}

// 8 values 0..255 narrowed to bytes. GCC narrows the generic vector lane by lane below AVX-512;
// two saturating packs do it at once (the values are in range, so saturation never acts).
Bytes narrow(Ints v) {
#if defined(__SSE4_1__) && !defined(__AVX512F__)
    __m128i half[2];
    std::memcpy(half, &v, sizeof v);
    const __m128i words = _mm_packus_epi32(half[0], half[1]);
    const __m128i bytes = _mm_packus_epi16(words, words);
    Bytes b;
    std::memcpy(&b, &bytes, sizeof b);
    return b;
#else
    return __builtin_convertvector(v, Bytes);
#endif
}

void toBytes(const float* src, std::size_t n, double factor, double offset, std::uint8_t* dst, std::size_t stride) {
    std::size_t k = 0;
    for (; k + kLanes <= n; k += kLanes) {
        const Bytes b = narrow(bytesOf(src + k, factor, offset));
        if (stride == 1) {
            std::memcpy(dst + k, &b, sizeof b);
        } else {
            for (std::size_t j = 0; j < kLanes; ++j) dst[(k + j) * stride] = b[j];
        }
    }
    for (; k < n; ++k) dst[k * stride] = std::uint8_t(byteOf(src[k], factor, offset));
}

PlaneRange range(const float* src, std::size_t n) {
    Floats lo = Floats{} + src[0], hi = lo, mag = Floats{}, check = Floats{};
    std::size_t k = 0;
    for (; k + kLanes <= n; k += kLanes) {
        const Floats v = loadFloats(src + k);
        lo = v < lo ? v : lo;
        hi = hi < v ? v : hi;
        const Floats a = v < 0 ? -v : v;
        mag = mag < a ? a : mag;
        check += v - v;  // 0 while finite; NaN, and stays NaN, from the first inf or NaN
    }
    PlaneRange r{lo[0], hi[0], mag[0], true};
    for (std::size_t j = 0; j < kLanes; ++j) {
        r.lo = std::min(r.lo, lo[j]);
        r.hi = std::max(r.hi, hi[j]);
        r.maxAbs = std::max(r.maxAbs, mag[j]);
        r.finite = r.finite && check[j] == 0;
    }
    for (; k < n; ++k) {
        r.lo = std::min(r.lo, src[k]);
        r.hi = std::max(r.hi, src[k]);
        r.maxAbs = std::max(r.maxAbs, std::fabs(src[k]));
        r.finite = r.finite && std::isfinite(src[k]);
    }
    return r;
}

double quantisationError(const float* xs, const float* weights, std::size_t n, float scale, int bias) {
    const double factor = 1.0 / double(scale), offset = double(bias);
    Doubles acc{};
    std::size_t k = 0;
    for (; k + kLanes <= n; k += kLanes) {
        const Doubles e = loadAsDoubles(xs + k) - decodedLanes(bytesOf(xs + k, factor, offset), scale, bias) * 255.0;
        acc += loadAsDoubles(weights + k) * e * e;
    }
    double sum = laneSum(acc);
    for (; k < n; ++k) {
        const double e =
            double(xs[k]) - double(units::coeffFromByte(byteOf(xs[k], factor, offset), scale, bias)) * 255.0;
        sum += double(weights[k]) * e * e;
    }
    return sum;
}

double byteError(const float* values, const std::uint8_t* bytes, const float* weights, std::size_t n, float scale,
                 int bias) {
    Doubles acc{};
    std::size_t k = 0;
    for (; k + kLanes <= n; k += kLanes) {
        Bytes b;
        std::memcpy(&b, bytes + k, sizeof b);
        const Doubles e =
            (loadAsDoubles(values + k) - decodedLanes(__builtin_convertvector(b, Ints), scale, bias)) * 255.0;
        acc += loadAsDoubles(weights + k) * e * e;
    }
    double sum = laneSum(acc);
    for (; k < n; ++k) {
        const double e = (double(values[k]) - double(units::coeffFromByte(bytes[k], scale, bias))) * 255.0;
        sum += double(weights[k]) * e * e;
    }
    return sum;
}

void colourWeights(const float* r, const float* g, const float* b, std::size_t n, float* out) {
    std::size_t k = 0;
    for (; k + kLanes <= n; k += kLanes) {
        const Doubles vr = clampLanes(loadAsDoubles(r + k), 0.0, 1.0), vg = clampLanes(loadAsDoubles(g + k), 0.0, 1.0),
                      vb = clampLanes(loadAsDoubles(b + k), 0.0, 1.0);
        const Floats w = __builtin_convertvector(vr * vr + vg * vg + vb * vb, Floats);
        std::memcpy(out + k, &w, sizeof w);
    }
    for (; k < n; ++k) {
        double w = 0;
        for (const float* c : {r, g, b}) {
            const double v = std::clamp(double(c[k]), 0.0, 1.0);
            w += v * v;
        }
        out[k] = float(w);
    }
}

// nearbyint for |x| < 2^22 in the default rounding mode (to nearest, ties to even): adding and
// subtracting 1.5 · 2^23 leaves x rounded to an integer. Larger magnitudes clamp to 0 or 255 either way.
Floats roundToNearest(Floats x) {
    constexpr float kMagic = 12582912.0f;  // 1.5 · 2^23
    const Floats big = x < 0 ? -x : x;
    const Floats rounded = (x + kMagic) - kMagic;
    return big < 4194304.0f ? rounded : x;  // 2^22
}

void rtiToBytes(const float* src, std::size_t n, float bias, float inverseScale, std::uint8_t* dst,
                std::size_t stride) {
    std::size_t k = 0;
    const Floats zero{}, top = Floats{} + 255.0f;
    for (; k + kLanes <= n; k += kLanes) {
        Floats v = roundToNearest((loadFloats(src + k) - bias) * inverseScale);
        v = v < zero ? zero : v;
        v = top < v ? top : v;
        const Bytes b = narrow(__builtin_convertvector(v, Ints));
        for (std::size_t j = 0; j < kLanes; ++j) dst[(k + j) * stride] = b[j];
    }
    for (; k < n; ++k)
        dst[k * stride] = std::uint8_t(std::clamp(std::nearbyint((src[k] - bias) * inverseScale), 0.0f, 255.0f));
}

}  // namespace

extern const QuantiseKernels kQuantiseKernels{toBytes, range, quantisationError, byteError, colourWeights, rtiToBytes};

}  // namespace ptm::detail::PTMKIT_SIMD_NS
