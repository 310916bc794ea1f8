// SPDX-License-Identifier: Apache-2.0
// The writers' kernels (format/quantise_kernels.hpp) at every SIMD level this CPU runs
// (simd::ForceLevel), in one process: each kernel gives the plain loop's bytes (and its sums, to
// the last bit at every level, to rounding against a sequential sum), and every writer gives the
// same file at every level.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <vector>

#include "fixtures.hpp"
#include "format/quantise_kernels.hpp"
#include "ptm/format.hpp"
#include "ptm/rti.hpp"
#include "simd/simd.hpp"
#include "ptm_test/simd_levels.hpp"

using namespace ptm;
using namespace ptm::test;

namespace {

const detail::QuantiseKernels& kernelsAt(simd::Level level) {
    simd::ForceLevel force(level);
    return detail::quantiseKernels();
}

// Values that land on and beside every rounding boundary of the byte grid (x.5 in bytes), beyond
// both ends, and signed zeros; n is not a multiple of 8, so the scalar tail runs too.
std::vector<float> awkwardValues(std::size_t n, double factor, double offset) {
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> byte(-20.0, 275.0);
    std::vector<float> v(n);
    for (std::size_t i = 0; i < n; ++i) {
        const double b = i % 3 == 0 ? std::floor(byte(rng)) + 0.5 : byte(rng);  // ties, then anything
        float x = float((b - offset) / factor);
        if (i % 5 == 1) x = std::nextafter(x, 1e30f);
        if (i % 7 == 2) x = std::nextafter(x, -1e30f);
        v[i] = x;
    }
    v[3] = 0.0f, v[4] = -0.0f;
    return v;
}

// The writer's rounding as the plain loop wrote it.
std::uint8_t referenceByte(float x, double factor, double offset) {
    return std::uint8_t(int(std::clamp(double(x) * factor + offset, 0.0, 255.0) + 0.5));
}

}  // namespace

TEST(SimdLevels, QuantisedBytesAreThePlainLoopsAtEveryLevel) {
    const double factor = 255.0 / 0.7, offset = 97.0;
    const std::vector<float> src = awkwardValues(1003, factor, offset);
    for (const std::size_t stride : {std::size_t(1), std::size_t(6)}) {
        std::vector<std::uint8_t> expected(src.size() * stride, 0xAB);
        for (std::size_t k = 0; k < src.size(); ++k) expected[k * stride] = referenceByte(src[k], factor, offset);
        for (const simd::Level level : supportedLevels()) {
            std::vector<std::uint8_t> got(src.size() * stride, 0xAB);
            kernelsAt(level).toBytes(src.data(), src.size(), factor, offset, got.data(), stride);
            EXPECT_EQ(got, expected) << simd::name(level) << " stride " << stride;
        }
    }
}

TEST(SimdLevels, RtiBytesAreThePlainLoopsAtEveryLevel) {
    const float bias = -0.4f, inverse = 255.0f / 1.3f;
    std::vector<float> src = awkwardValues(1003, inverse, -bias * inverse);
    src[5] = 1e20f, src[6] = -1e20f, src[7] = bias + 4194304.5f / inverse;  // far outside: clamped either way
    std::vector<std::uint8_t> expected(src.size() * 3, 0xAB);
    for (std::size_t k = 0; k < src.size(); ++k)
        expected[k * 3] = std::uint8_t(std::clamp(std::nearbyint((src[k] - bias) * inverse), 0.0f, 255.0f));
    for (const simd::Level level : supportedLevels()) {
        std::vector<std::uint8_t> got(src.size() * 3, 0xAB);
        kernelsAt(level).rtiToBytes(src.data(), src.size(), bias, inverse, got.data(), 3);
        EXPECT_EQ(got, expected) << simd::name(level);
    }
}

TEST(SimdLevels, RangeIsThePlainLoopsAtEveryLevel) {
    std::mt19937 rng(3);
    std::normal_distribution<float> value(0.1f, 2.0f);
    std::vector<float> v(517);
    for (float& x : v) x = value(rng);
    for (const simd::Level level : supportedLevels()) {
        const detail::QuantiseKernels& k = kernelsAt(level);
        for (std::size_t n : {std::size_t(1), std::size_t(7), std::size_t(8), v.size()}) {
            const detail::PlaneRange r = k.range(v.data(), n);
            EXPECT_EQ(r.lo, *std::min_element(v.begin(), v.begin() + std::ptrdiff_t(n)))
                << simd::name(level) << " n " << n;
            EXPECT_EQ(r.hi, *std::max_element(v.begin(), v.begin() + std::ptrdiff_t(n)))
                << simd::name(level) << " n " << n;
            float mag = 0;
            for (std::size_t i = 0; i < n; ++i) mag = std::max(mag, std::fabs(v[i]));
            EXPECT_EQ(r.maxAbs, mag) << simd::name(level) << " n " << n;
            EXPECT_TRUE(r.finite) << simd::name(level) << " n " << n;
        }
        // A non-finite value anywhere (in a block or in the tail) is found.
        for (const float bad : {std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity(),
                                -std::numeric_limits<float>::infinity()})
            for (const std::size_t at : {std::size_t(0), std::size_t(13), v.size() - 1}) {
                std::vector<float> w = v;
                w[at] = bad;
                EXPECT_FALSE(k.range(w.data(), w.size()).finite)
                    << simd::name(level) << " at " << at << " value " << bad;
            }
    }
}

TEST(SimdLevels, ErrorSumsAreTheSameAtEveryLevelAndMatchTheSequentialSum) {
    const float scale = 0.9f;
    const int bias = 40;
    std::vector<float> xs = awkwardValues(2053, 1.0 / scale, bias), weights(xs.size()), values(xs.size());
    std::vector<std::uint8_t> bytes(xs.size());
    std::mt19937 rng(5);
    std::uniform_real_distribution<float> unit(0.0f, 1.0f);
    for (std::size_t i = 0; i < xs.size(); ++i) {
        weights[i] = unit(rng);
        values[i] = xs[i] / 255.0f;
        bytes[i] = std::uint8_t(rng());
    }
    double sequentialQuantisation = 0, sequentialBytes = 0;
    for (std::size_t i = 0; i < xs.size(); ++i) {
        const int byte = referenceByte(xs[i], 1.0 / double(scale), bias);
        const double e = double(xs[i]) - double(units::coeffFromByte(byte, scale, bias)) * 255.0;
        sequentialQuantisation += double(weights[i]) * e * e;
        const double f = (double(values[i]) - double(units::coeffFromByte(bytes[i], scale, bias))) * 255.0;
        sequentialBytes += double(weights[i]) * f * f;
    }
    const detail::QuantiseKernels& scalar = kernelsAt(simd::Level::Scalar);
    const double q0 = scalar.quantisationError(xs.data(), weights.data(), xs.size(), scale, bias);
    const double b0 = scalar.byteError(values.data(), bytes.data(), weights.data(), xs.size(), scale, bias);
    EXPECT_NEAR(q0, sequentialQuantisation, 1e-12 * sequentialQuantisation);
    EXPECT_NEAR(b0, sequentialBytes, 1e-12 * sequentialBytes);
    for (const simd::Level level : supportedLevels()) {
        const detail::QuantiseKernels& k = kernelsAt(level);
        EXPECT_EQ(k.quantisationError(xs.data(), weights.data(), xs.size(), scale, bias), q0) << simd::name(level);
        EXPECT_EQ(k.byteError(values.data(), bytes.data(), weights.data(), xs.size(), scale, bias), b0)
            << simd::name(level);
    }
}

TEST(SimdLevels, ColourWeightsAreThePlainLoopsAtEveryLevel) {
    std::mt19937 rng(9);
    std::uniform_real_distribution<float> colour(-0.3f, 1.4f);  // beyond both ends of the clamp
    const std::size_t n = 301;
    std::vector<float> r(n), g(n), b(n), expected(n);
    for (std::size_t i = 0; i < n; ++i) {
        r[i] = colour(rng), g[i] = colour(rng), b[i] = colour(rng);
        double w = 0;
        for (const float c : {r[i], g[i], b[i]}) {
            const double v = std::clamp(double(c), 0.0, 1.0);
            w += v * v;
        }
        expected[i] = float(w);
    }
    for (const simd::Level level : supportedLevels()) {
        std::vector<float> got(n);
        kernelsAt(level).colourWeights(r.data(), g.data(), b.data(), n, got.data());
        EXPECT_EQ(got, expected) << simd::name(level);
    }
}

TEST(SimdLevels, WrittenFilesAreIdenticalAtEveryLevel) {
    // 132 x 70: a multiple of 4 (JPEG) but not of 8, with outliers that make clipping pay and
    // colours above 1 that the writer re-splits.
    Ptm lrgb = smoothPtm(132, 70, PtmFormat::Lrgb, 4);
    lrgb.at(0, 5, 5) = 9.0f, lrgb.at(3, 100, 60) = -7.0f, lrgb.at(7, 17, 33) = 1.6f;
    Ptm rgb = smoothPtm(132, 70, PtmFormat::Rgb, 6);
    rgb.at(2, 50, 10) = 5.0f;
    Rti rti;
    rti.width = 37, rti.height = 11, rti.bands = 3, rti.terms = 9;
    rti.coeffs.resize(rti.pixelCount() * 27);
    std::mt19937 rng(2);
    std::normal_distribution<float> coeff(0.0f, 0.6f);
    for (float& c : rti.coeffs) c = coeff(rng);
    std::vector<std::vector<std::uint8_t>> reference;
    for (const simd::Level level : supportedLevels()) {
        simd::ForceLevel force(level);
        WriteParams jpeg;
        jpeg.format = FileFormat::JpegLrgb;
        WriteParams v11;
        v11.version = "PTM_1.1";
        const std::vector<std::vector<std::uint8_t>> files = {encodePtm(lrgb), encodePtm(lrgb, v11),
                                                              encodePtm(lrgb, jpeg), encodePtm(rgb), encodeRti(rti)};
        if (reference.empty()) reference = files;
        for (std::size_t f = 0; f < files.size(); ++f)
            EXPECT_EQ(files[f], reference[f]) << simd::name(level) << " file " << f;
    }
}
