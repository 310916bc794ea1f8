// SPDX-License-Identifier: Apache-2.0
// HSH .rti: synthetic buffers (layout, units, validation), relighting formula, the real vase.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <numbers>

#include "fixtures.hpp"
#include "ptm/error.hpp"
#include "ptm/rti.hpp"
#include "ptm_test/test_data.hpp"

using namespace ptm;
using namespace ptm::test;

namespace {

// The value rtiFile stores for (pixel k, band, term t).
float expectedValue(int k, int band, int t) {
    return float(std::uint8_t(k * 31 + band * 7 + t * 3)) / 255.0f * (1.0f + float(t)) + -0.5f * float(t);
}

std::string errorOf(const Bytes& b) {
    try {
        decodeRti(b, "v.rti");
    } catch (const Error& e) {
        EXPECT_EQ(e.file(), "v.rti");
        return e.what();
    }
    return "no error";
}

}  // namespace

TEST(Rti, DecodesPixelBandTermOrderTopRowFirst) {
    const Rti r = decodeRti(rtiFile(3, 2, 9));
    ASSERT_EQ(r.width, 3);
    ASSERT_EQ(r.height, 2);
    ASSERT_EQ(r.bands, 3);
    ASSERT_EQ(r.terms, 9);
    for (int y = 0; y < 2; ++y)
        for (int x = 0; x < 3; ++x)
            for (int b = 0; b < 3; ++b)
                for (int t = 0; t < 9; ++t)  // near: the compiler may fuse the multiply-add
                    ASSERT_NEAR(r.at(b, t, x, y), expectedValue(y * 3 + x, b, t), 1e-6);
}

TEST(Rti, AcceptsLfHeadersWithoutCommentsAndFourTerms) {
    const Rti r = decodeRti(rtiFile(2, 2, 4, "3\n2 2 3\n4 2 1\n"));
    EXPECT_EQ(r.terms, 4);
    EXPECT_NEAR(r.at(2, 3, 1, 1), expectedValue(3, 2, 3), 1e-6);
}

TEST(Rti, BasisMatchesTheFormulaAndRelightsByIt) {
    const Vec3 light{0.3f, -0.4f, 0.8f};
    const std::array<float, 9> h = hshBasis(light);
    const Vec3 l = normalized(light);
    const double pi = std::numbers::pi, c = l.z, s = std::sqrt(c - c * c);
    double phi = std::atan2(l.y, l.x);
    phi += 2 * pi;  // atan2 is negative here; the formula wraps to [0, 2pi)
    EXPECT_NEAR(h[0], 1 / std::sqrt(2 * pi), 1e-6);
    EXPECT_NEAR(h[1], std::sqrt(6 / pi) * std::cos(phi) * s, 1e-6);
    EXPECT_NEAR(h[2], std::sqrt(3 / (2 * pi)) * (2 * c - 1), 1e-6);
    EXPECT_NEAR(h[3], std::sqrt(6 / pi) * std::sin(phi) * s, 1e-6);
    EXPECT_NEAR(h[4], std::sqrt(30 / pi) * std::cos(2 * phi) * (c * c - c), 1e-6);
    EXPECT_NEAR(h[5], std::sqrt(30 / pi) * std::cos(phi) * (2 * c - 1) * s, 1e-6);
    EXPECT_NEAR(h[6], std::sqrt(5 / (2 * pi)) * (1 - 6 * c + 6 * c * c), 1e-6);
    EXPECT_NEAR(h[7], std::sqrt(30 / pi) * std::sin(phi) * (2 * c - 1) * s, 1e-6);
    EXPECT_NEAR(h[8], std::sqrt(30 / pi) * std::sin(2 * phi) * (c * c - c), 1e-6);

    const Rti r = decodeRti(rtiFile(4, 3, 9));
    const std::vector<float> f = relightFloat(r, light);
    const std::vector<std::uint8_t> b8 = relight8(r, light).pixels;
    for (int k = 0; k < 12; ++k)
        for (int band = 0; band < 3; ++band) {
            double sum = 0;
            for (int t = 0; t < 9; ++t) sum += double(expectedValue(k, band, t)) * h[t];
            const double clamped = std::clamp(sum, 0.0, 1.0);
            EXPECT_NEAR(f[std::size_t(k) * 3 + band], clamped, 1e-5);
            EXPECT_EQ(b8[std::size_t(k) * 3 + band], std::uint8_t(f[std::size_t(k) * 3 + band] * 255.0f + 0.5f));
        }
}

TEST(Rti, LightsBelowTheHorizonAreClampedToIt) {
    EXPECT_EQ(hshBasis({1, 0, -0.5f}), hshBasis({1, 0, 0}));
    EXPECT_THROW(hshBasis({0, 0, 0}), Error);
}

TEST(Rti, GrayImagesRepeatTheirBandInRgbInEveryModeAndRoundTrip) {
    // A 1-band image relights as the 3-band image with that band in R, G and B: in the default
    // mode too (which once filled only R).
    Rti gray;
    gray.width = 5, gray.height = 3, gray.bands = 1, gray.terms = 9;
    for (int t = 0; t < 9; ++t)
        for (int k = 0; k < 15; ++k) gray.coeffs.push_back(expectedValue(k, 0, t) * 0.4f);
    Rti rgb = gray;
    rgb.bands = 3;
    rgb.coeffs.clear();
    for (int b = 0; b < 3; ++b) rgb.coeffs.insert(rgb.coeffs.end(), gray.coeffs.begin(), gray.coeffs.end());
    for (const RelightMode mode :
         {RelightMode::Default, RelightMode::DiffuseGain, RelightMode::Specular, RelightMode::Normals}) {
        RelightParams p;
        p.mode = mode;
        const std::vector<float> g = relightFloat(gray, {0.3f, -0.2f, 0.9f}, p),
                                 c = relightFloat(rgb, {0.3f, -0.2f, 0.9f}, p);
        ASSERT_EQ(g.size(), c.size());
        double lit = 0;
        for (std::size_t k = 0; k < g.size(); ++k) {
            ASSERT_NEAR(g[k], c[k], 2e-6) << "mode " << int(mode) << " value " << k;
            if (mode != RelightMode::Normals) {
                ASSERT_EQ(g[k], g[k - k % 3]) << "mode " << int(mode) << ": channels differ at " << k;
            }
            lit += g[k];
        }
        EXPECT_GT(lit / double(g.size()), 0.005) << "mode " << int(mode);  // not all black
    }
    EXPECT_EQ(relight8(gray, {0, 0, 1}), relight8(rgb, {0, 0, 1}));
    // Written and read back as a 1-band file ("width height 1").
    const std::vector<std::uint8_t> bytes = encodeRti(gray);
    EXPECT_NE(std::string(bytes.begin(), bytes.begin() + 20).find("\n5 3 1\n"), std::string::npos);
    const Rti back = decodeRti(bytes);
    EXPECT_EQ(back.bands, 1);
    ASSERT_EQ(back.coeffs.size(), gray.coeffs.size());
    for (std::size_t k = 0; k < back.coeffs.size(); ++k)
        EXPECT_NEAR(back.coeffs[k], gray.coeffs[k], back.scale[k / 15] / 510 + 1e-6) << k;
    // Malformed images are refused in the default mode as in the others.
    Rti broken = gray;
    broken.coeffs.pop_back();
    EXPECT_THROW(relightFloat(broken, {0, 0, 1}), Error);
    broken = rgb;
    broken.bands = 2;
    EXPECT_THROW(relight8(broken, {0, 0, 1}), Error);
}

TEST(RtiRejects, BadHeadersAndSizes) {
    EXPECT_NE(errorOf({}).find("empty file"), std::string::npos);
    EXPECT_NE(errorOf(rtiFile(2, 2, 9, "#c\n1\n2 2 3\n9 2 1\n")).find("type: RTI type '1' is not supported"),
              std::string::npos);
    EXPECT_NE(errorOf(rtiFile(2, 2, 9, "3\n2 0 3\n9 2 1\n")).find("height: '0' is outside 1..65536"),
              std::string::npos);
    EXPECT_NE(errorOf(rtiFile(2, 2, 9, "3\n2 2\n9 2 1\n")).find("size: expected 3 numbers"), std::string::npos);
    EXPECT_NE(errorOf(rtiFile(2, 2, 9, "3\n2 2 4\n9 2 1\n")).find("bands: 4 colour bands are not supported"),
              std::string::npos);
    EXPECT_NE(errorOf(rtiFile(2, 2, 16, "3\n2 2 3\n16 2 1\n")).find("terms: 16 terms are not supported"),
              std::string::npos);
    EXPECT_NE(errorOf(rtiFile(2, 2, 9, "3\n2 2 3\n9 2 4\n")).find("element size: only 1-byte"), std::string::npos);
    EXPECT_NE(errorOf(bytesOf("3\n2 2 3\n")).find("basis: missing"), std::string::npos);
    const Bytes good = rtiFile(2, 2, 9);
    EXPECT_NE(errorOf(Bytes(good.begin(), good.end() - 1)).find("payload: truncated"), std::string::npos);
    EXPECT_NE(errorOf(rtiFile(2, 2, 9, "3\n65536 65536 3\n9 2 1\n")).find("payload: truncated"), std::string::npos);
    Bytes nan = good;
    const std::size_t header = std::string("#HSH1.2\r\n3\r\n2 2 3\r\n9 2 1\r\n").size();
    appendFloat(nan, std::nanf(""));
    std::copy(nan.end() - 4, nan.end(), nan.begin() + std::ptrdiff_t(header + 4));  // scale of term 1
    nan.resize(good.size());
    EXPECT_NE(errorOf(nan).find("term 1 has a non-finite scale or bias"), std::string::npos);
}

TEST(RtiRejects, GridsWhoseValuesAFloatCannotHold) {
    // A finite scale of 3e38 with a bias of 3e38 decodes to infinity at byte 255: refused,
    // naming the field and the term, instead of handing out inf coefficients.
    const std::size_t header = std::string("#HSH1.2\r\n3\r\n2 2 3\r\n9 2 1\r\n").size();
    Bytes big = rtiFile(2, 2, 9);
    Bytes value;
    appendFloat(value, 3e38f);
    std::copy(value.begin(), value.end(), big.begin() + std::ptrdiff_t(header + 4 * 2));          // scale of term 2
    std::copy(value.begin(), value.end(), big.begin() + std::ptrdiff_t(header + 4 * 9 + 4 * 2));  // bias of term 2
    const std::string what = errorOf(big);
    EXPECT_NE(what.find("scale: term 2: scale 3e+38 and bias 3e+38 give coefficients too large for a float"),
              std::string::npos)
        << what;
    // The largest grid the reader accepts decodes to finite values.
    Bytes edge = rtiFile(2, 2, 9);
    value.clear();
    appendFloat(value, 1e30f * 0.99f);
    std::copy(value.begin(), value.end(), edge.begin() + std::ptrdiff_t(header + 4 * 2));
    for (const float v : decodeRti(edge).coeffs) EXPECT_TRUE(std::isfinite(v));
}

TEST(RtiWrite, RefusesUnrepresentableCoefficientsNamingPlaneAndPixel) {
    for (const float bad : {3e38f, std::nanf(""), -INFINITY}) {
        Rti r = decodeRti(rtiFile(3, 2, 4));
        r.scale.clear(), r.bias.clear();
        r.coeffs[std::size_t(1 * 4 + 2) * r.pixelCount() + 1 * 3 + 2] = bad;  // band G, term 2, pixel (2, 1)
        try {
            encodeRti(r);
            ADD_FAILURE() << "accepted " << bad;
        } catch (const Error& e) {
            EXPECT_NE(std::string(e.what()).find("HSH plane G.h2 at pixel (2, 1)"), std::string::npos) << e.what();
        }
    }
    Rti r = decodeRti(rtiFile(3, 2, 4));
    r.scale[1] = 3e38f, r.bias[1] = 3e38f;
    EXPECT_THROW(encodeRti(r), Error);
}

TEST(Vase, DecodesTheRealFile) {
    PTMKIT_REQUIRE_DATA(path, "rti/vase.rti");
    const Rti r = readRti(path);
    EXPECT_EQ(r.width, 320);
    EXPECT_EQ(r.height, 470);
    EXPECT_EQ(r.bands, 3);
    EXPECT_EQ(r.terms, 9);
    Exec one;
    one.threads = 1;
    const std::vector<std::uint8_t> lit = relight8(r, {0, 0, 1}, {}, one).pixels;
    EXPECT_EQ(lit, relight8(r, {0, 0, 1}).pixels);  // any thread count
    // The vase is a turquoise glazed object on a black background: the centre column is lit,
    // G > B > R (hue about 160 degrees); the top-left corner is background. That is the file's
    // own colour: band 0 is red in every reader of the format we know (docs/format.md).
    double g = 0, rsum = 0, bsum = 0, corner = 0;
    for (int y = 100; y < 400; ++y) {
        const std::size_t k = (std::size_t(y) * 320 + 160) * 3;
        rsum += lit[k];
        g += lit[k + 1];
        bsum += lit[k + 2];
    }
    EXPECT_GT(bsum, 1.1 * rsum);
    EXPECT_GT(g, 1.05 * bsum);
    for (int y = 0; y < 10; ++y)
        for (int x = 0; x < 10; ++x) corner += lit[(std::size_t(y) * 320 + x) * 3 + 1];
    EXPECT_GT(g / 300, 80.0);
    EXPECT_GT(g, 1.15 * rsum);
    EXPECT_LT(corner / 100, 30.0);
}
