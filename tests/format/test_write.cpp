// SPDX-License-Identifier: Apache-2.0
// Writing: scale/bias choice, round trips of every writable format, header layout, bad options.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "fixtures.hpp"
#include "ptm/error.hpp"

using namespace ptm;
using namespace ptm::test;

namespace {

// Largest |a - b| of plane q, in units of that plane's quantisation step (scale/255 for
// coefficients, 1/255 for colour), over the values inside the range the file can hold (the
// writer may clip a few outliers; see WriterClipsOnlyWhenThatLowersTheTotalError).
double maxErrorInSteps(const Ptm& a, const Ptm& b, int q) {
    const bool colour = a.kind() == PtmFormat::Lrgb && q >= 6;
    const int i = a.kind() == PtmFormat::Lrgb ? q : q % 6;
    const double step = colour ? 1.0 / 255 : double(b.file.scale[i]) / 255;
    const double lo = colour ? 0.0 : -b.file.bias[i] * step, hi = colour ? 1.0 : (255 - b.file.bias[i]) * step;
    double worst = 0;
    for (std::size_t k = 0; k < a.pixelCount(); ++k)
        if (a.plane(q)[k] >= lo - step / 2 && a.plane(q)[k] <= hi + step / 2)
            worst = std::max(worst, std::abs(double(a.plane(q)[k]) - double(b.plane(q)[k])) / step);
    return worst;
}

std::string headerText(const Bytes& file, const PtmHeader& h) {
    return std::string(file.begin(), file.begin() + std::ptrdiff_t(h.info.headerBytes));
}

}  // namespace

TEST(ScaleBias, WidensTheRangeToIncludeZeroInsteadOfClampingTheBias) {
    // All positive: bias 0, the whole byte range spans [0, hi].
    auto sb = detail::chooseScaleBias(100.0, 200.0);
    EXPECT_EQ(sb.bias, 0);
    EXPECT_NEAR(sb.scale, 200.0 / 255, 1e-6);
    // All negative: bias 255.
    sb = detail::chooseScaleBias(-90.0, -10.0);
    EXPECT_EQ(sb.bias, 255);
    EXPECT_NEAR(sb.scale, 90.0 / 255, 1e-6);
}

TEST(ScaleBias, ConstantAndZeroPlanesNeedNoDivision) {
    const auto zero = detail::chooseScaleBias(0.0, 0.0);
    EXPECT_EQ(zero.scale, 1.0f);
    EXPECT_EQ(zero.bias, 0);
    const auto constant = detail::chooseScaleBias(-3.0, -3.0);
    EXPECT_GT(constant.scale, 0.0f);
    EXPECT_NEAR((0 - constant.bias) * double(constant.scale), -3.0, 1e-6);  // byte 0 is exactly the value
}

TEST(ScaleBias, EveryValueOfTheRangeFitsAndTheStepIsNearlyMinimal) {
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(-300.0, 300.0);
    for (int trial = 0; trial < 2000; ++trial) {
        double lo = u(rng), hi = u(rng);
        if (lo > hi) std::swap(lo, hi);
        const auto sb = detail::chooseScaleBias(lo, hi);
        ASSERT_GE(sb.bias, 0);
        ASSERT_LE(sb.bias, 255);
        const double span = std::max(hi, 0.0) - std::min(lo, 0.0);
        // The ends map into 0..255 without clamping...
        ASSERT_GE(std::min(lo, 0.0) / sb.scale + sb.bias, -1e-9);
        ASSERT_LE(std::max(hi, 0.0) / sb.scale + sb.bias, 255 + 1e-9);
        // ...with a step at most one byte level coarser than the ideal span / 255.
        ASSERT_GE(sb.scale, span / 255 * (1 - 1e-6));
        ASSERT_LE(sb.scale, span / 254 * (1 + 1e-6));
    }
}

TEST(Write, RoundTripsRawFormatsWithinHalfAQuantisationStep) {
    struct Case {
        PtmFormat kind;
        FileFormat format;
        const char* version;
    };
    for (const Case c :
         {Case{PtmFormat::Lrgb, FileFormat::Lrgb, "PTM_1.2"}, Case{PtmFormat::Lrgb, FileFormat::Lrgb, "PTM_1.1"},
          Case{PtmFormat::Rgb, FileFormat::Rgb, "PTM_1.2"}}) {
        SCOPED_TRACE(std::string(fileFormatName(c.format)) + " " + c.version);
        const Ptm p = smoothPtm(37, 23, c.kind);
        WriteParams o;
        o.format = c.format;
        o.version = c.version;
        const Bytes file = encodePtm(p, o);
        const Ptm back = decodePtm(file);
        ASSERT_EQ(back.kind(), c.kind);
        EXPECT_EQ(back.file.version, c.version);
        EXPECT_EQ(back.file.format, c.format);
        for (int i = 0; i < 6; ++i) {
            EXPECT_GE(back.file.bias[i], 0);
            EXPECT_LE(back.file.bias[i], 255);
        }
        for (int q = 0; q < p.planes(); ++q) EXPECT_LE(maxErrorInSteps(p, back, q), 0.5 + 1e-3) << "plane " << q;
    }
}

TEST(Write, WriterClipsOnlyWhenThatLowersTheTotalError) {
    // RGB, every value weighs the same: clipping one far outlier costs more than the coarser step
    // of 64² pixels, so the full range is kept and every value is within half a step.
    Ptm p = smoothPtm(64, 64, PtmFormat::Rgb);
    p.plane(rgbCoeffPlane(1, 2))[100] = 40.0f;
    const Ptm back = decodePtm(encodePtm(p));
    EXPECT_NEAR(double(back.plane(rgbCoeffPlane(1, 2))[100]), 40.0, back.file.scale[2] / 255 * 0.501);
    for (int q = 0; q < p.planes(); ++q) EXPECT_LE(maxErrorInSteps(p, back, q), 0.5 + 1e-3) << "plane " << q;
    // The chosen scales never give a larger total error than the full ranges.
    for (int i = 0; i < 6; ++i) {
        std::vector<float> xs;
        double lo = 0, hi = 0;
        for (int c = 0; c < 3; ++c)
            for (std::size_t k = 0; k < p.pixelCount(); ++k) {
                xs.push_back(p.plane(rgbCoeffPlane(c, i))[k] * 255);
                lo = std::min(lo, double(xs.back())), hi = std::max(hi, double(xs.back()));
            }
        const std::vector<float> ones(xs.size(), 1.0f);
        const double chosen = detail::quantisationError(xs, ones, {back.file.scale[i], back.file.bias[i]});
        EXPECT_LE(chosen, detail::quantisationError(xs, ones, detail::chooseScaleBias(lo, hi))) << "coefficient " << i;
    }
}

TEST(Write, RewritingAFileKeepsItsValuesExactly) {
    const Ptm p = smoothPtm(40, 30, PtmFormat::Lrgb);
    const Ptm once = decodePtm(encodePtm(p));
    EXPECT_EQ(decodePtm(encodePtm(once)).data(), once.data());
}

TEST(Write, LrgbCoefficientsOfBlackPixelsDoNotSetTheRange) {
    // A black pixel (colour 0) with a huge luminance relights to black whatever is stored: its
    // coefficients are clipped and the other pixels keep a fine step.
    Ptm p = smoothPtm(32, 32, PtmFormat::Lrgb);
    for (int k = 0; k < 6; ++k) p.plane(k)[7] = 120.0f;
    for (int c = 6; c < 9; ++c) p.plane(c)[7] = 0.0f;
    const Ptm back = decodePtm(encodePtm(p));
    for (int k = 0; k < 6; ++k) EXPECT_LT(back.file.scale[k], 10.0f) << "coefficient " << k;
    for (int q = 0; q < p.planes(); ++q) EXPECT_LE(maxErrorInSteps(p, back, q), 0.5 + 1e-3) << "plane " << q;
    // The black pixel still relights to black.
    for (int c = 6; c < 9; ++c) EXPECT_EQ(back.plane(c)[7], 0.0f);
}

TEST(Write, RangeExcludingZeroKeepsBiasInRangeAndValuesExact) {
    Ptm p = smoothPtm(16, 8, PtmFormat::Lrgb);
    for (std::size_t k = 0; k < p.pixelCount(); ++k) {
        p.plane(5)[k] = 0.5f + 0.4f * float(k) / float(p.pixelCount());   // [0.5, 0.9]: excludes 0
        p.plane(0)[k] = -0.9f + 0.4f * float(k) / float(p.pixelCount());  // [-0.9, -0.5]
    }
    const Ptm back = decodePtm(encodePtm(p));
    EXPECT_EQ(back.file.bias[5], 0);
    EXPECT_EQ(back.file.bias[0], 255);
    EXPECT_LE(maxErrorInSteps(p, back, 5), 0.5 + 1e-3);
    EXPECT_LE(maxErrorInSteps(p, back, 0), 0.5 + 1e-3);
}

TEST(Write, ConstantPlanesRoundTrip) {
    Ptm p(8, 4, PtmFormat::Lrgb);  // all zero
    std::fill(p.plane(5), p.plane(5) + p.pixelCount(), 0.75f);
    std::fill(p.plane(2), p.plane(2) + p.pixelCount(), -0.25f);
    const Ptm back = decodePtm(encodePtm(p));
    for (int q = 0; q < 9; ++q)
        for (std::size_t k = 0; k < p.pixelCount(); ++k) ASSERT_NEAR(back.plane(q)[k], p.plane(q)[k], 1e-6);
}

TEST(Write, HeaderHasSeparateSizeLinesLfEndingsNoTrailingBlanksAndRowsBottomUp) {
    Ptm p(4, 3, PtmFormat::Lrgb);
    p.at(6, 0, 0) = 1.0f;  // top-left red = 255: stored in the last file row
    const Bytes file = encodePtm(p);
    const PtmHeader h = parsePtmHeader(file);
    const std::string text = headerText(file, h);
    EXPECT_EQ(text.find('\r'), std::string::npos);
    EXPECT_EQ(text.find(" \n"), std::string::npos);
    EXPECT_EQ(text.rfind("PTM_1.2\nPTM_FORMAT_LRGB\n4\n3\n", 0), 0u) << text;
    const std::size_t colourBlock = h.info.headerBytes + 6 * 12;
    const std::size_t topLeft = colourBlock + (2 * 4 + 0) * 3;
    for (std::size_t k = colourBlock; k < file.size(); ++k) EXPECT_EQ(file[k], k == topLeft ? 255 : 0) << k;
}

TEST(Write, ColoursAreClampedToTheByteRange) {
    Ptm p(4, 1, PtmFormat::Lrgb);
    p.at(6, 0, 0) = 1.7f;
    p.at(7, 0, 0) = -0.2f;
    const Ptm back = decodePtm(encodePtm(p));
    EXPECT_EQ(back.at(6, 0, 0), 1.0f);
    EXPECT_EQ(back.at(7, 0, 0), 0.0f);
}

// RMS difference in 8-bit levels between two LRGB PTMs relit (unclamped) at lights spread over
// the upper hemisphere: what a viewer shows of a writer's error.
double relitDifference(const Ptm& a, const Ptm& b) {
    double sum = 0, count = 0;
    for (const double elevation : {30.0, 50.0, 70.0, 90.0})
        for (const double azimuth : {0.0, 60.0, 120.0, 180.0, 240.0, 300.0}) {
            const double e = elevation * M_PI / 180, z = azimuth * M_PI / 180;
            const double u = std::cos(e) * std::cos(z), v = std::cos(e) * std::sin(z);
            const double row[6] = {u * u, v * v, u * v, u, v, 1};
            for (std::size_t k = 0; k < a.pixelCount(); ++k) {
                double la = 0, lb = 0;
                for (int j = 0; j < 6; ++j) la += row[j] * a.plane(j)[k], lb += row[j] * b.plane(j)[k];
                for (int c = 6; c < 9; ++c) {
                    const double d = (la * a.plane(c)[k] - lb * b.plane(c)[k]) * 255;
                    sum += d * d, count += 1;
                }
            }
        }
    return std::sqrt(sum / count);
}

TEST(Write, JpegLrgbRoundTripsWithinAStatedTolerance) {
    // The writer spends each plane's bytes where the relit error shows (per-plane quantisation),
    // so the tolerance is stated on the relit image: at quality 95 on smooth data, within 2x of
    // the raw LRGB file's own quantisation error, and every plane within 8 of its steps.
    const Ptm p = smoothPtm(64, 40, PtmFormat::Lrgb, 3);
    WriteParams o;
    o.format = FileFormat::JpegLrgb;
    o.jpegQuality = 95;
    const Bytes file = encodePtm(p, o);
    const Ptm back = decodePtm(file), raw = decodePtm(encodePtm(p));
    EXPECT_EQ(back.file.format, FileFormat::JpegLrgb);
    EXPECT_EQ(back.file.jpegQuality, 95);
    const PtmHeader h = parsePtmHeader(file);
    for (int q = 0; q < 9; ++q) {
        EXPECT_EQ(h.sideSize[std::size_t(q)] % 5, 0) << "plane " << q;  // 5-byte records
        // Inversion only of a reference; never the plane itself.
        EXPECT_TRUE(h.transform[std::size_t(q)] == 0 ||
                    (h.transform[std::size_t(q)] == 1 && h.reference[std::size_t(q)] >= 0));
        EXPECT_NE(h.reference[std::size_t(q)], q);
    }
    const double jpegError = relitDifference(p, back), rawError = relitDifference(p, raw);
    std::printf("relit RMS vs the float PTM: JPEG q95 %.3f levels, raw LRGB %.3f levels, %zu bytes\n", jpegError,
                rawError, file.size());
    EXPECT_LE(jpegError, 2 * rawError);
    for (int q = 0; q < 9; ++q) EXPECT_LT(maxErrorInSteps(p, back, q), 8.0) << "plane " << q;
}

TEST(WriteRejects, BadOptionsAndData) {
    const Ptm lrgb = smoothPtm(8, 4, PtmFormat::Lrgb), rgb = smoothPtm(8, 4, PtmFormat::Rgb);
    auto expectError = [](const Ptm& p, WriteParams o, const std::string& field, const std::string& problem) {
        try {
            encodePtm(p, o);
            ADD_FAILURE() << "no error for " << problem;
        } catch (const Error& e) {
            EXPECT_EQ(e.field(), field) << e.what();
            EXPECT_NE(std::string(e.what()).find(problem), std::string::npos) << e.what();
        }
    };
    WriteParams o;
    o.format = FileFormat::JpegLrgb;
    expectError(rgb, o, "format", "cannot write an RGB PTM as PTM_FORMAT_JPEG_LRGB");
    o.format = FileFormat::Rgb;
    expectError(lrgb, o, "format", "cannot write an LRGB PTM as PTM_FORMAT_RGB");
    o.format = FileFormat::JpegLrgb;
    o.jpegQuality = 0;
    expectError(lrgb, o, "JPEG quality", "outside 1..100");
    o.jpegQuality = 90;
    expectError(smoothPtm(10, 4, PtmFormat::Lrgb), o, "width", "width 10 is not a multiple of 4");
    o = {};
    o.version = "PTM_2.0";
    expectError(lrgb, o, "version", "'PTM_2.0' is not PTM_1.0, PTM_1.1 or PTM_1.2");
    Ptm bad = lrgb;
    bad.at(3, 1, 1) = std::nanf("");
    expectError(bad, {}, "coefficients", "plane 3 holds NaN or infinite values");
    expectError(Ptm(), {}, "size", "empty PTM");
}

TEST(Write, RefusesUnrepresentableCoefficientsNamingPlaneAndPixel) {
    // A coefficient whose scale a float cannot hold (the reader multiplies by it) and a NaN: both
    // refused before any byte is written, the message naming the plane and the pixel.
    for (const float bad : {1e30f, std::numeric_limits<float>::quiet_NaN(), -std::numeric_limits<float>::infinity()}) {
        for (const PtmFormat kind : {PtmFormat::Lrgb, PtmFormat::Rgb}) {
            Ptm p = smoothPtm(8, 6, kind);
            p.at(3, 5, 2) = bad;
            try {
                encodePtm(p);
                ADD_FAILURE() << "accepted " << bad;
            } catch (const Error& e) {
                const std::string what = e.what();
                EXPECT_NE(what.find("plane 3"), std::string::npos) << what;
                EXPECT_NE(what.find("pixel (5, 2)"), std::string::npos) << what;
            }
        }
    }
}

TEST(Write, RandomAndExtremeCoefficientsReadBackWithinTheStep) {
    // Random arrays over many magnitudes (up to the largest a .ptm scale can hold): every value
    // inside the written range reads back within half a step, the rest is clipped to the range.
    std::mt19937 rng(11);
    std::uniform_real_distribution<float> u(-1.0f, 1.0f);
    for (const float magnitude : {1e-6f, 1e-2f, 1.0f, 1e3f, 1e8f, 1e25f}) {
        for (const PtmFormat kind : {PtmFormat::Lrgb, PtmFormat::Rgb}) {
            Ptm p(16, 12, kind);
            for (int q = 0; q < p.planes(); ++q)
                for (std::size_t k = 0; k < p.pixelCount(); ++k)
                    p.plane(q)[k] = kind == PtmFormat::Lrgb && q >= 6 ? std::abs(u(rng)) : magnitude * u(rng);
            const Ptm back = decodePtm(encodePtm(p));
            for (const float v : back.data()) ASSERT_TRUE(std::isfinite(v)) << magnitude;
            for (int q = 0; q < p.planes(); ++q)
                EXPECT_LE(maxErrorInSteps(p, back, q), 0.5 + 1e-3) << magnitude << " plane " << q;
        }
    }
}
