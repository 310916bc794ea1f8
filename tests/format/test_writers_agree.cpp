// SPDX-License-Identifier: Apache-2.0
// Writers and readers agree: random and extreme coefficient arrays through every core writer
// (.ptm RGB, LRGB, JPEG_LRGB; HSH .rti). Each either refuses, naming the plane and the pixel, or
// writes a file our reader decodes to finite values within the format's step of what was given
// (clipped values: within the written range). The coefficient EXR/TIFF writers of the tool are
// held to the same rule in tests/cli/test_coefficient_files.cpp.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <string>

#include "fixtures.hpp"
#include "ptm/error.hpp"
#include "ptm/rti.hpp"

using namespace ptm;
using namespace ptm::test;

namespace {

constexpr float kMagnitudes[] = {1e-6f, 1e-2f, 1.0f, 1e3f, 1e8f, 1e25f};
constexpr float kBadValues[] = {std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity(),
                                -std::numeric_limits<float>::infinity(), 1e30f, -3e38f};

// A value of one of the magnitudes, random sign, or (one case in four) one bad value planted at a
// random pixel. Returns the planted (plane, pixel) or (-1, 0).
struct Planted {
    int plane = -1;
    std::size_t pixel = 0;
};

template <typename Fill>
Planted fillRandom(std::mt19937& rng, int planes, std::size_t pixels, float magnitude, Fill&& set) {
    std::uniform_real_distribution<float> u(-1.0f, 1.0f);
    for (int q = 0; q < planes; ++q)
        for (std::size_t k = 0; k < pixels; ++k) set(q, k, magnitude * u(rng));
    Planted planted;
    if (rng() % 4 == 0) {
        planted.plane = int(rng() % unsigned(planes));
        planted.pixel = rng() % pixels;
        set(planted.plane, planted.pixel, kBadValues[rng() % std::size(kBadValues)]);
    }
    return planted;
}

bool isBad(float v) { return !(std::abs(v) < 1e30f); }

void expectNamesPixel(const std::string& what, std::size_t pixel, int width) {
    const std::string at = "pixel (" + std::to_string(pixel % std::size_t(width)) + ", " +
                           std::to_string(pixel / std::size_t(width)) + ")";
    EXPECT_NE(what.find(at), std::string::npos) << what;
}

}  // namespace

TEST(WritersAgree, PtmVariantsRefuseOrReadBackWithinTheStep) {
    for (const unsigned seed : {1u, 2u, 3u}) {
        std::mt19937 rng(seed);
        for (const float magnitude : kMagnitudes)
            for (const FileFormat format : {FileFormat::Rgb, FileFormat::Lrgb, FileFormat::JpegLrgb}) {
                const PtmFormat kind = format == FileFormat::Rgb ? PtmFormat::Rgb : PtmFormat::Lrgb;
                Ptm p(16, 8, kind);
                const bool lrgb = kind == PtmFormat::Lrgb;
                const Planted planted =
                    fillRandom(rng, p.planes(), p.pixelCount(), magnitude, [&](int q, std::size_t k, float v) {
                        // LRGB colours are [0, 1] by definition (the writer clamps them).
                        p.plane(q)[k] = lrgb && q >= 6 && !isBad(v) ? std::abs(v) / magnitude : v;
                    });
                const bool bad = planted.plane >= 0 && isBad(p.plane(planted.plane)[planted.pixel]);
                WriteParams o;
                o.format = format;
                SCOPED_TRACE("seed " + std::to_string(seed) + " magnitude " + std::to_string(magnitude) + " format " +
                             std::to_string(int(format)));
                Bytes file;
                try {
                    file = encodePtm(p, o);
                } catch (const Error& e) {
                    const std::string what = e.what();
                    EXPECT_TRUE(bad) << what;
                    // A huge finite colour is moved into L (the writer keeps L·C): the refusal may
                    // name the luminance plane it overflows, still at the planted pixel.
                    const bool colourMoved =
                        lrgb && planted.plane >= 6 && std::isfinite(p.plane(planted.plane)[planted.pixel]);
                    if (!colourMoved) {
                        EXPECT_NE(what.find("plane " + std::to_string(planted.plane)), std::string::npos) << what;
                    }
                    expectNamesPixel(what, planted.pixel, p.width());
                    continue;
                }
                // Written: only a bad colour value may have been accepted (NaN/inf colours are refused too).
                if (bad) {
                    EXPECT_TRUE(lrgb && planted.plane >= 6 && std::isfinite(p.plane(planted.plane)[planted.pixel]));
                }
                const Ptm back = decodePtm(file);
                for (int q = 0; q < p.planes(); ++q) {
                    const bool colour = lrgb && q >= 6;
                    const int i = lrgb ? q : q % 6;
                    const double step = colour ? 1.0 / 255 : double(back.file.scale[i]) / 255;
                    const double lo = colour ? 0 : -back.file.bias[i] * step,
                                 hi = colour ? 1 : (255 - back.file.bias[i]) * step;
                    // Raw formats: half a step of the value clipped to the range; JPEG is lossy, its values stay in the
                    // range.
                    const double tolerance = format == FileFormat::JpegLrgb ? hi - lo : step / 2 * (1 + 1e-3);
                    for (std::size_t k = 0; k < p.pixelCount(); ++k) {
                        const float v = back.plane(q)[k];
                        ASSERT_TRUE(std::isfinite(v)) << "plane " << q;
                        EXPECT_GE(v, lo - step * 1e-3) << "plane " << q;
                        EXPECT_LE(v, hi + step * 1e-3) << "plane " << q;
                        if (bad && k == planted.pixel) continue;  // its colour was moved into L: checked by range
                        const double given = std::clamp(double(p.plane(q)[k]), lo, hi);
                        EXPECT_LE(std::abs(double(v) - given), tolerance) << "plane " << q << " pixel " << k;
                    }
                }
            }
    }
}

TEST(WritersAgree, RtiRefusesOrReadsBackWithinTheStep) {
    static const char* bands[] = {"R", "G", "B"};
    for (const unsigned seed : {1u, 2u, 3u}) {
        std::mt19937 rng(seed);
        for (const float magnitude : kMagnitudes)
            for (const int terms : {4, 9}) {
                Rti r;
                r.width = 8, r.height = 6, r.bands = 3, r.terms = terms;
                r.coeffs.resize(r.pixelCount() * 3 * std::size_t(terms));
                const Planted planted = fillRandom(
                    rng, 3 * terms, r.pixelCount(), magnitude,
                    [&](int q, std::size_t k, float v) { r.coeffs[std::size_t(q) * r.pixelCount() + k] = v; });
                const bool bad =
                    planted.plane >= 0 && isBad(r.coeffs[std::size_t(planted.plane) * r.pixelCount() + planted.pixel]);
                SCOPED_TRACE("seed " + std::to_string(seed) + " magnitude " + std::to_string(magnitude));
                Bytes file;
                try {
                    file = encodeRti(r);
                } catch (const Error& e) {
                    const std::string what = e.what();
                    EXPECT_TRUE(bad) << what;
                    const std::string plane =
                        std::string(bands[planted.plane / terms]) + ".h" + std::to_string(planted.plane % terms);
                    EXPECT_NE(what.find("plane " + plane), std::string::npos) << what;
                    expectNamesPixel(what, planted.pixel, r.width);
                    continue;
                }
                EXPECT_FALSE(bad);
                const Rti back = decodeRti(file);
                for (int q = 0; q < 3 * terms; ++q) {
                    const int t = q % terms;
                    const double step = double(back.scale[t]) / 255;
                    for (std::size_t k = 0; k < r.pixelCount(); ++k) {
                        const float v = back.coeffs[std::size_t(q) * r.pixelCount() + k];
                        ASSERT_TRUE(std::isfinite(v));
                        const double given = r.coeffs[std::size_t(q) * r.pixelCount() + k];
                        // Half a step, plus float rounding of byte/255*scale + bias.
                        EXPECT_LE(std::abs(double(v) - given), step / 2 + 1e-6 * (std::abs(given) + step))
                            << "plane " << q;
                    }
                }
            }
    }
}
