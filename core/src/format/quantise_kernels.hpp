// SPDX-License-Identifier: Apache-2.0
#pragma once
// The writers' per-value passes (quantise_kernels.cpp), one table per SIMD level: float -> byte
// quantisation, range scans and the written-error sums that choose each scale and bias
// (format/write.cpp, rti/rti_write.cpp). Built without FMA contraction and summing in a fixed
// order of 8 lanes, so every level computes the same bytes and the same sums, hence the same
// scales, biases and files.

#include <cstddef>
#include <cstdint>

#include "simd/simd.hpp"

namespace ptm::detail {

/// What one pass over a plane finds: its extremes, largest magnitude, and whether every value is
/// finite (when not, lo, hi and maxAbs mean nothing).
struct PlaneRange {
    float lo = 0, hi = 0, maxAbs = 0;
    bool finite = true;
};

struct QuantiseKernels {
    /// dst[k · stride] = int(clamp(double(src[k]) · factor + offset, 0, 255) + 0.5), k < n
    /// (the .ptm writer's rounding).
    void (*toBytes)(const float* src, std::size_t n, double factor, double offset, std::uint8_t* dst,
                    std::size_t stride);
    /// lo, hi, max |value| of src[0..n), n >= 1, and whether all are finite.
    PlaneRange (*range)(const float* src, std::size_t n);
    /// Σ weights[k] · e², e = xs[k] − (the value the reader decodes from xs[k] written with
    /// scale/bias) · 255, xs in file units (write.cpp's quantisationError).
    double (*quantisationError)(const float* xs, const float* weights, std::size_t n, float scale, int bias);
    /// Σ weights[k] · ((values[k] − the value the reader decodes from bytes[k]) · 255)²: the
    /// error of bytes read back (a JPEG's decoded plane) against the plane written.
    double (*byteError)(const float* values, const std::uint8_t* bytes, const float* weights, std::size_t n,
                        float scale, int bias);
    /// out[k] = Σ_c clamp(c[k], 0, 1)², in double then rounded to float, for c = r, g, b.
    void (*colourWeights)(const float* r, const float* g, const float* b, std::size_t n, float* out);
    /// dst[k · stride] = clamp(nearbyint((src[k] − bias) · inverseScale), 0, 255) (the .rti writer's rounding).
    void (*rtiToBytes)(const float* src, std::size_t n, float bias, float inverseScale, std::uint8_t* dst,
                       std::size_t stride);
};
PTMKIT_SIMD_TABLES(QuantiseKernels, kQuantiseKernels)

/// The table of the active level.
inline const QuantiseKernels& quantiseKernels() { return simd::select(kQuantiseKernelsLevels()); }

}  // namespace ptm::detail
