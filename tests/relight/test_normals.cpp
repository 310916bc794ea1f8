// SPDX-License-Identifier: Apache-2.0
// Normals and the enhancement modes: polynomials with known maxima, the diffuse-gain identity,
// hand-computed specular pixels, and the normal map of the real tablet.

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <vector>

#include "ptm/format.hpp"
#include "ptm/relight.hpp"
#include "relight/relight_internal.hpp"
#include "ptm_test/synthetic.hpp"
#include "ptm_test/test_data.hpp"

using namespace ptm;
using ptm::test::onePixel;

namespace {

// L = 1 - 2(u-p)^2 - (u-p)(v-q) - (v-q)^2: a concave bowl with its peak at (p, q).
std::array<float, 6> peakAt(double p, double q) {
    return {-2.0f, -1.0f, -1.0f, float(4 * p + q), float(p + 2 * q), float(1 - 2 * p * p - p * q - q * q)};
}

// L = 1 - (u-p)^2 - (v-q)^2: a round bowl, whose maximum over the disc is the disc point nearest (p, q).
std::array<float, 6> roundPeakAt(double p, double q) {
    return {-1.0f, -1.0f, 0.0f, float(2 * p), float(2 * q), float(1 - p * p - q * q)};
}

void expectNormal(const std::array<float, 6>& a, Vec3 want, float tol = 1e-5f) {
    const Vec3 n = polynomialNormal(a.data());
    EXPECT_NEAR(n.x, want.x, tol);
    EXPECT_NEAR(n.y, want.y, tol);
    EXPECT_NEAR(n.z, want.z, tol);
}

std::array<float, 9> lrgb(const std::array<float, 6>& a, float r, float g, float b) {
    return {a[0], a[1], a[2], a[3], a[4], a[5], r, g, b};
}

}  // namespace

TEST(Normals, StationaryPointInsideTheDisc) {
    expectNormal(peakAt(0.2, 0.5), {0.2f, 0.5f, std::sqrt(1 - 0.04f - 0.25f)});
    expectNormal(peakAt(-0.3, -0.1), {-0.3f, -0.1f, std::sqrt(1 - 0.09f - 0.01f)});
    expectNormal(peakAt(0, 0), {0, 0, 1});
}

TEST(Normals, ElsewhereThePeakOfTheLinearTerms) {
    // Not a concave peak inside the disc: the normal of the Lambertian part, (a3, a4, max(a5, 0)).
    expectNormal(roundPeakAt(2, 0), {1, 0, 0});  // peak outside, a5 = -3
    expectNormal(roundPeakAt(-1.2, 1.6), {-0.6f, 0.8f, 0});
    const float n = std::sqrt(1 + 0.04f);
    expectNormal({0, 0, 0, std::cos(1.0f), std::sin(1.0f), 0.2f},  // a plane: exactly n·l
                 {std::cos(1.0f) / n, std::sin(1.0f) / n, 0.2f / n});
    expectNormal({1, -1, 0, 0.5f, 0, 0}, {1, 0, 0});   // saddle
    expectNormal({1, 1, 0, -0.1f, 0, 0}, {-1, 0, 0});  // bowl (minimum)
    expectNormal({1, -1, 0, 0.3f, 0.4f, 1.2f}, {0.3f / 1.3f, 0.4f / 1.3f, 1.2f / 1.3f});
    // No linear part and no positive constant: the rim's maximum (cos 2t is largest at t = 0, pi).
    const Vec3 rim = polynomialNormal(std::array<float, 6>{1, -1, 0, 0, 0, -0.5f}.data());
    EXPECT_NEAR(std::abs(rim.x), 1.0f, 1e-5f);
    EXPECT_NEAR(rim.z, 0.0f, 1e-6f);
}

TEST(Normals, DegeneratePolynomialsPointUp) {
    expectNormal({0, 0, 0, 0, 0, 0}, {0, 0, 1});
    expectNormal({0, 0, 0, 0, 0, 0.7f}, {0, 0, 1});
    const float nan = std::numeric_limits<float>::quiet_NaN();
    expectNormal({nan, 0, 0, 0, 0, 1}, {0, 0, 1});
}

TEST(Normals, AreTheConcavePeakOrTheLinearTermsPeak) {
    // Property check on random polynomials: a concave L whose peak lies inside the disc gives its
    // maximum over the disc (against a dense grid, up to its resolution); any other gives the
    // direction (a3, a4, max(a5, 0)).
    std::mt19937 rng(1);
    std::uniform_real_distribution<float> d(-1, 1);
    int concave = 0;
    for (int trial = 0; trial < 400; ++trial) {
        std::array<float, 6> a;
        for (float& v : a) v = d(rng);
        const Vec3 n = polynomialNormal(a.data());
        EXPECT_NEAR(n.x * n.x + n.y * n.y + n.z * n.z, 1.0f, 1e-5f);
        EXPECT_GE(n.z, 0.0f);
        float best = -1e30f;
        for (int i = 0; i <= 200; ++i)
            for (int j = 0; j <= 200; ++j) {
                const float u = -1 + i / 100.0f, v = -1 + j / 100.0f;
                if (u * u + v * v <= 1) best = std::max(best, evalPolynomial(a.data(), u, v));
            }
        const double det = 4.0 * a[0] * a[1] - double(a[2]) * a[2];
        const double pu = (double(a[2]) * a[4] - 2.0 * a[1] * a[3]) / det,
                     pv = (double(a[2]) * a[3] - 2.0 * a[0] * a[4]) / det;
        if (det > 0 && a[0] < 0 && pu * pu + pv * pv <= 1) {
            ++concave;
            EXPECT_GE(evalPolynomial(a.data(), n.x, n.y), best - 1e-5f) << "trial " << trial;
        } else {
            const double z = std::max(0.0f, a[5]), norm = std::sqrt(double(a[3]) * a[3] + double(a[4]) * a[4] + z * z);
            EXPECT_NEAR(n.x, a[3] / norm, 1e-5) << "trial " << trial;
            EXPECT_NEAR(n.y, a[4] / norm, 1e-5) << "trial " << trial;
            EXPECT_NEAR(n.z, z / norm, 1e-5) << "trial " << trial;
        }
    }
    EXPECT_GT(concave, 10);  // both cases are exercised
}

TEST(Normals, ComputeNormalsOverAView) {
    // computeNormals gives lambertianNormal per pixel (its accuracy: tests/material, relief tests).
    Ptm p(2, 1, PtmFormat::Lrgb);
    const auto a = peakAt(0.3, -0.4), b = roundPeakAt(2, 0);
    for (int i = 0; i < 6; ++i) p.at(i, 0, 0) = a[i], p.at(i, 1, 0) = b[i];
    const auto n = computeNormals(p);
    ASSERT_EQ(n.size(), 6u);
    const Vec3 na = lambertianNormal(a.data()), nb = lambertianNormal(b.data());
    EXPECT_EQ(n[0], na.x);
    EXPECT_EQ(n[1], na.y);
    EXPECT_EQ(n[2], na.z);
    EXPECT_EQ(n[3], nb.x);
    EXPECT_EQ(n[5], nb.z);
    EXPECT_GT(na.x, 0.3f);  // a tilted peak: the Lambertian normal leans the same way, further
    EXPECT_LT(na.y, -0.4f);
    EXPECT_GT(nb.x, 0.9f);
    std::vector<float> bgr(6);
    computeNormals(CoeffView::of(p), RgbBuffer<float>{bgr.data(), 6, true});
    EXPECT_EQ(bgr[0], n[2]);
    EXPECT_EQ(bgr[2], n[0]);
}

TEST(Normals, LambertianNormalOfALambertianPolynomial) {
    // The polynomial a Lambertian pixel fits to over the dome's lights: its peak is too flat, the
    // Lambertian normal is the pixel's normal (within 2 degrees).
    for (const Vec3 truth : {Vec3{0.0f, 0.0f, 1.0f}, Vec3{0.5f, 0.0f, 0.866f}, Vec3{-0.3f, 0.4f, 0.866f}}) {
        // Least squares of n.l over 300 lights at elevations 25..75 degrees.
        double ata[6][6] = {}, atb[6] = {};
        for (int k = 0; k < 300; ++k) {
            const double e = (25 + 50.0 * (k + 0.5) / 300) * std::numbers::pi / 180, az = k * 2.399963229728653;
            const double l[3] = {std::cos(e) * std::cos(az), std::cos(e) * std::sin(az), std::sin(e)};
            const double m[6] = {l[0] * l[0], l[1] * l[1], l[0] * l[1], l[0], l[1], 1};
            const double v = std::max(0.0, truth.x * l[0] + truth.y * l[1] + truth.z * l[2]);
            for (int i = 0; i < 6; ++i) {
                atb[i] += m[i] * v;
                for (int j = 0; j < 6; ++j) ata[i][j] += m[i] * m[j];
            }
        }
        for (int i = 0; i < 6; ++i)  // Gauss-Jordan (symmetric positive definite)
            for (int r = 0; r < 6; ++r) {
                if (r == i) continue;
                const double f = ata[r][i] / ata[i][i];
                for (int j = 0; j < 6; ++j) ata[r][j] -= f * ata[i][j];
                atb[r] -= f * atb[i];
            }
        float a[6];
        for (int i = 0; i < 6; ++i) a[i] = float(atb[i] / ata[i][i]);
        const Vec3 n = lambertianNormal(a), peak = polynomialNormal(a);
        const double cosErr = n.x * truth.x + n.y * truth.y + n.z * truth.z;
        EXPECT_GT(cosErr, std::cos(2 * std::numbers::pi / 180)) << truth.x << "," << truth.y;
        if (truth.x != 0) EXPECT_LT(std::abs(peak.x), std::abs(n.x) - 0.02f);  // the peak is flatter
    }
}

TEST(Normals, RgbKindUsesTheLuminancePolynomial) {
    // R peaks at (0.5, 0), G and B are flat: luminance 0.299 R + const, so the normal is R's.
    std::array<float, 18> c{};
    const auto r = peakAt(0.5, 0);
    for (int i = 0; i < 6; ++i) c[rgbCoeffPlane(0, i)] = r[i];
    c[rgbCoeffPlane(1, 5)] = 0.8f;
    c[rgbCoeffPlane(2, 5)] = 0.3f;
    const auto n = computeNormals(onePixel(c));
    std::array<float, 6> luminance{};
    for (int i = 0; i < 6; ++i) luminance[i] = 0.299f * r[i];
    luminance[5] += 0.587f * 0.8f + 0.114f * 0.3f;
    const Vec3 want = lambertianNormal(luminance.data());
    EXPECT_NEAR(n[0], want.x, 1e-5f);
    EXPECT_NEAR(n[1], want.y, 1e-5f);
    EXPECT_GT(n[0], 0.5f);
}

TEST(Enhance, NormalsVisualisation) {
    RelightParams p;
    p.mode = RelightMode::Normals;
    const auto a = peakAt(0.3, -0.4);
    const auto f = relightFloat(onePixel(lrgb(a, 1, 1, 1)), {1, 2, 3}, p);
    const Vec3 n = lambertianNormal(a.data());
    EXPECT_NEAR(f[0], (n.x + 1) / 2, 1e-5f);
    EXPECT_NEAR(f[1], (n.y + 1) / 2, 1e-5f);
    EXPECT_NEAR(f[2], (n.z + 1) / 2, 1e-5f);
}

TEST(Enhance, DiffuseGainCoefficientsAreGainTimesLPlusTangentPlane) {
    // g L + (1 - g) T, T the tangent plane of L at (nu, nv): checked at random points.
    std::mt19937 rng(2);
    std::uniform_real_distribution<float> d(-1, 1);
    for (int trial = 0; trial < 50; ++trial) {
        float a[6], out[6];
        for (float& v : a) v = d(rng);
        const float nu = 0.7f * d(rng), nv = 0.7f * d(rng), g = 1 + 4 * (d(rng) + 1);
        detail::diffuseGainCoeffs(a, nu, nv, g, out);
        const float du = 2 * a[0] * nu + a[2] * nv + a[3], dv = 2 * a[1] * nv + a[2] * nu + a[4];
        for (int k = 0; k < 5; ++k) {
            const float u = d(rng), v = d(rng);
            const float tangent = evalPolynomial(a, nu, nv) + du * (u - nu) + dv * (v - nv);
            EXPECT_NEAR(evalPolynomial(out, u, v), g * evalPolynomial(a, u, v) + (1 - g) * tangent, 1e-4f);
        }
    }
}

TEST(Enhance, DiffuseGainHandComputedPixel) {
    // L' = 2 L - T at (0, 0), T the tangent plane of L at the normal's (nu, nv); times the colour.
    RelightParams p;
    p.mode = RelightMode::DiffuseGain;
    const auto a = roundPeakAt(0.2, -0.1);
    const Ptm px = onePixel(lrgb(a, 1, 0.5f, 0.25f));
    const Vec3 n = lambertianNormal(a.data());
    const float du = 2 * a[0] * n.x + a[2] * n.y + a[3], dv = 2 * a[1] * n.y + a[2] * n.x + a[4];
    const float tangent = evalPolynomial(a.data(), n.x, n.y) - du * n.x - dv * n.y;
    const float want = 2 * a[5] - tangent;
    ASSERT_GT(want, 0.1f);
    const auto f = relightFloat(px, {0, 0, 1}, p);
    EXPECT_NEAR(f[0], want, 1e-5f);
    EXPECT_NEAR(f[1], want * 0.5f, 1e-5f);
    EXPECT_NEAR(f[2], want * 0.25f, 1e-5f);
    p.gain = 1;  // gain 1 is the default rendering
    EXPECT_EQ(relight8(px, {0.3f, 0.2f, 0.9f}, p).pixels, relight8(px, {0.3f, 0.2f, 0.9f}).pixels);
}

TEST(Enhance, SpecularHandComputedPixel) {
    // n = (0,0,1), L = 1 - u^2 - v^2.
    const std::array<float, 6> bowl = roundPeakAt(0, 0);
    const Ptm px = onePixel(lrgb(bowl, 0.5f, 0.25f, 0));
    RelightParams p;
    p.mode = RelightMode::Specular;
    // Head-on light: H = n, highlight ks, L = 1: kd c + ks.
    auto f = relightFloat(px, {0, 0, 1}, p);
    EXPECT_NEAR(f[0], 0.4f * 0.5f + 0.7f, 1e-6f);
    EXPECT_NEAR(f[1], 0.4f * 0.25f + 0.7f, 1e-6f);
    EXPECT_NEAR(f[2], 0.7f, 1e-6f);
    // Light 60 degrees off: H is 30 degrees off n, L = 1 - sin^2 60 = 0.25; exponent 4.
    p.exponent = 4;
    const float s60 = std::sin(float(std::numbers::pi / 3)), c60 = std::cos(float(std::numbers::pi / 3));
    f = relightFloat(px, {s60, 0, c60}, p);
    const float spec = 0.7f * std::pow(std::cos(float(std::numbers::pi / 6)), 4.0f);
    EXPECT_NEAR(f[0], (0.4f * 0.5f + spec) * 0.25f, 1e-5f);
    EXPECT_NEAR(f[2], spec * 0.25f, 1e-5f);
    // Straight down: no half vector, no highlight; L at (2, 0) is negative -> black.
    EXPECT_EQ(relight8(px, {0, 0, -1}, p).pixels, (std::vector<std::uint8_t>{0, 0, 0}));
}

TEST(Enhance, SpecularRgbKind) {
    // Channels R = bowl, G = 0.5 bowl, B = 0: out_c = kd L_c + ks s Y, Y = (0.299 + 0.2935) bowl.
    std::array<float, 18> c{};
    const std::array<float, 6> bowl{-1, -1, 0, 0, 0, 1};
    for (int i = 0; i < 6; ++i) c[rgbCoeffPlane(0, i)] = bowl[i], c[rgbCoeffPlane(1, i)] = 0.5f * bowl[i];
    RelightParams p;
    p.mode = RelightMode::Specular;
    p.ks = 0.5f;
    const auto f = relightFloat(onePixel(c), {0, 0, 1}, p);
    const float Y = 0.299f + 0.587f * 0.5f;
    EXPECT_NEAR(f[0], std::min(1.0f, 0.4f + 0.5f * Y), 1e-5f);
    EXPECT_NEAR(f[1], 0.4f * 0.5f + 0.5f * Y, 1e-5f);
    EXPECT_NEAR(f[2], 0.5f * Y, 1e-5f);
}

TEST(Enhance, ResultsIndependentOfThreadCount) {
    const Ptm p = ptm::test::randomPtm(300, 200, PtmFormat::Rgb, 9);
    for (RelightMode mode : {RelightMode::DiffuseGain, RelightMode::Normals}) {
        RelightParams params;
        params.mode = mode;
        const auto one = relightFloat(p, {-0.3f, 0.4f, 0.8f}, params, Exec{1, {}});
        for (int t : {2, 3}) EXPECT_EQ(relightFloat(p, {-0.3f, 0.4f, 0.8f}, params, Exec{t, {}}), one);
    }
    const auto n1 = computeNormals(p, Exec{1, {}});
    EXPECT_EQ(computeNormals(p, Exec{3, {}}), n1);
}

TEST(Normals, RealTabletIsPlausible) {
    PTMKIT_REQUIRE_DATA(path, "ptm/tablet1.ptm");
    const Ptm p = readPtm(path);
    const auto n = computeNormals(p);
    const int w = p.width(), h = p.height();
    double zSum = 0;
    for (std::size_t i = 0; i < p.pixelCount(); ++i) zSum += n[3 * i + 2];
    EXPECT_GT(zSum / double(p.pixelCount()), 0.8) << "a tablet photographed face-on is mostly facing the camera";
    // The tablet's rims bend away from the camera: on the middle rows, the first bright columns
    // from the left lean left (nx < 0), those from the right lean right.
    auto rimNx = [&](bool left) {
        double sum = 0;
        int count = 0;
        const auto lit = relight8(p, {0, 0, 1}).pixels;
        for (int y = h / 3; y < 2 * h / 3; ++y) {
            int x = left ? 0 : w - 1;
            while (x >= 0 && x < w && lit[3 * (std::size_t(y) * w + x) + 1] < 60) x += left ? 1 : -1;
            for (int k = 0; k < 6 && x >= 0 && x < w; ++k, x += left ? 1 : -1)
                sum += n[3 * (std::size_t(y) * w + x)], ++count;
        }
        return count ? sum / count : 0.0;
    };
    EXPECT_LT(rimNx(true), -0.1);
    EXPECT_GT(rimNx(false), 0.1);
}
