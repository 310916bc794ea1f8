// SPDX-License-Identifier: Apache-2.0
// The orthonormal bases: their defining property (coefficient distance = function L2 distance
// over the domain, checked against an independent quadrature), inverses, the table of docs/format.md,
// the canonical LRGB split and the feature images.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "ptm/basis.hpp"
#include "ptm/error.hpp"

namespace {

using ptm::Basis;
using Coeffs = std::array<double, 6>;

double poly(const Coeffs& a, double u, double v) {
    return a[0] * u * u + a[1] * v * v + a[2] * u * v + a[3] * u + a[4] * v + a[5];
}

// 5-point Gauss-Legendre on [-1, 1]: exact for polynomials up to degree 9.
constexpr double kGaussX[5] = {-0.9061798459386640, -0.5384693101056831, 0.0, 0.5384693101056831, 0.9061798459386640};
constexpr double kGaussW[5] = {0.2369268850561891, 0.4786286704993665, 0.5688888888888889, 0.4786286704993665,
                               0.2369268850561891};

// ∫∫ g over the square [-1,1]² (tensor Gauss) or the unit disk (Gauss in r, uniform in θ).
template <class F>
double integrate(Basis domain, F g) {
    double s = 0;
    if (domain == Basis::Legendre) {
        for (int i = 0; i < 5; ++i)
            for (int j = 0; j < 5; ++j) s += kGaussW[i] * kGaussW[j] * g(kGaussX[i], kGaussX[j]);
        return s;
    }
    constexpr int kAngles = 24;  // exact for trigonometric polynomials of degree < 24
    for (int i = 0; i < 5; ++i) {
        const double r = 0.5 * (kGaussX[i] + 1.0), wr = 0.5 * kGaussW[i] * r;
        for (int k = 0; k < kAngles; ++k) {
            const double t = 2.0 * std::numbers::pi * k / kAngles;
            s += wr * (2.0 * std::numbers::pi / kAngles) * g(r * std::cos(t), r * std::sin(t));
        }
    }
    return s;
}

Coeffs randomCoeffs(std::mt19937& rng) {
    std::uniform_real_distribution<double> d(-2.0, 2.0);
    Coeffs a;
    for (double& x : a) x = d(rng);
    return a;
}

double dist2(const Coeffs& x, const Coeffs& y) {
    double s = 0;
    for (int k = 0; k < 6; ++k) s += (x[k] - y[k]) * (x[k] - y[k]);
    return s;
}

class BasisTest : public ::testing::TestWithParam<Basis> {};

TEST_P(BasisTest, CoefficientDistanceIsFunctionL2Distance) {
    std::mt19937 rng(42);
    for (int trial = 0; trial < 200; ++trial) {
        const Coeffs a1 = randomCoeffs(rng), a2 = randomCoeffs(rng);
        const double integral = integrate(GetParam(), [&](double u, double v) {
            const double d = poly(a1, u, v) - poly(a2, u, v);
            return d * d;
        });
        const double coeff = dist2(ptm::toBasis(GetParam(), a1), ptm::toBasis(GetParam(), a2));
        EXPECT_NEAR(coeff, integral, 1e-9 * std::max(1.0, integral)) << "trial " << trial;
    }
}

TEST_P(BasisTest, RawCoefficientDistanceIsNot) {
    // The paper's warning: raw a distances are not function distances (so the test above is not vacuous).
    const Coeffs a1{1, 0, 0, 0, 0, 0}, a2{0, 0, 0, 0, 0, 0};
    const double integral = integrate(GetParam(), [&](double u, double v) { return std::pow(poly(a1, u, v), 2); });
    EXPECT_GT(std::abs(dist2(a1, a2) - integral), 0.1);
}

TEST_P(BasisTest, BasisFunctionsAreOrthonormal) {
    for (int i = 0; i < 6; ++i)
        for (int j = 0; j < 6; ++j) {
            Coeffs bi{}, bj{};
            bi[i] = 1;
            bj[j] = 1;
            const Coeffs fi = ptm::fromBasis(GetParam(), bi), fj = ptm::fromBasis(GetParam(), bj);
            const double ip =
                integrate(GetParam(), [&](double u, double v) { return poly(fi, u, v) * poly(fj, u, v); });
            EXPECT_NEAR(ip, i == j ? 1.0 : 0.0, 1e-12) << i << "," << j;
        }
}

TEST_P(BasisTest, ForwardThenBackIsIdentity) {
    std::mt19937 rng(7);
    for (int trial = 0; trial < 100; ++trial) {
        const Coeffs a = randomCoeffs(rng);
        const Coeffs back = ptm::fromBasis(GetParam(), ptm::toBasis(GetParam(), a));
        for (int k = 0; k < 6; ++k) EXPECT_NEAR(back[k], a[k], 1e-12);
        const Coeffs fwd = ptm::toBasis(GetParam(), ptm::fromBasis(GetParam(), a));
        for (int k = 0; k < 6; ++k) EXPECT_NEAR(fwd[k], a[k], 1e-12);
    }
}

INSTANTIATE_TEST_SUITE_P(Both, BasisTest, ::testing::Values(Basis::Legendre, Basis::Disk),
                         [](const auto& info) { return std::string(ptm::basisName(info.param)); });

TEST(Basis, LegendreMatchesTheCorrectedTable) {
    // docs/format.md, "Orthonormal bases": b = M⁻ᵀ·a.
    const double r3 = std::sqrt(3.0), r45 = std::sqrt(45.0);
    std::mt19937 rng(3);
    for (int trial = 0; trial < 20; ++trial) {
        const Coeffs a = randomCoeffs(rng);
        const Coeffs b = ptm::toBasis(Basis::Legendre, a);
        EXPECT_NEAR(b[0], 2 * a[5] + (2.0 / 3.0) * (a[0] + a[1]), 1e-12);
        EXPECT_NEAR(b[1], (2 / r3) * a[3], 1e-12);
        EXPECT_NEAR(b[2], (2 / r3) * a[4], 1e-12);
        EXPECT_NEAR(b[3], (2.0 / 3.0) * a[2], 1e-12);
        EXPECT_NEAR(b[4], (4 / r45) * a[0], 1e-12);
        EXPECT_NEAR(b[5], (4 / r45) * a[1], 1e-12);
        const Coeffs back = ptm::fromBasis(Basis::Legendre, b);
        EXPECT_NEAR(back[5], b[0] / 2 - (r45 / 12) * (b[4] + b[5]), 1e-12);
        EXPECT_NEAR(back[0], (r45 / 4) * b[4], 1e-12);
    }
}

TEST(Basis, DiskConstantFunction) {
    // The first disk function is the normalised constant 1/sqrt(π): L ≡ 1 has b = (sqrt(π), 0, ...).
    const Coeffs b = ptm::toBasis(Basis::Disk, Coeffs{0, 0, 0, 0, 0, 1});
    EXPECT_NEAR(b[0], std::sqrt(std::numbers::pi), 1e-12);
    for (int k = 1; k < 6; ++k) EXPECT_NEAR(b[k], 0.0, 1e-12);
}

ptm::Ptm randomPtm(int w, int h, ptm::PtmFormat kind, std::uint32_t seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> coeff(-0.5f, 0.5f), colour(0.05f, 1.0f), mean(0.3f, 1.5f);
    ptm::Ptm p(w, h, kind);
    for (std::size_t i = 0; i < p.pixelCount(); ++i) {
        const int functions = kind == ptm::PtmFormat::Rgb ? 3 : 1;
        for (int f = 0; f < functions; ++f) {
            for (int k = 0; k < 5; ++k) p.plane(6 * f + k)[i] = coeff(rng);
            p.plane(6 * f + 5)[i] = mean(rng);
        }
        if (kind == ptm::PtmFormat::Lrgb)
            for (int c = 0; c < 3; ++c) p.plane(6 + c)[i] = colour(rng);
    }
    return p;
}

TEST(Features, RoundTripAllSpaces) {
    for (ptm::PtmFormat kind : {ptm::PtmFormat::Lrgb, ptm::PtmFormat::Rgb})
        for (ptm::FeatureSpace space : {ptm::FeatureSpace::Orthonormal, ptm::FeatureSpace::Raw})
            for (Basis basis : {Basis::Legendre, Basis::Disk}) {
                const ptm::Ptm p = randomPtm(7, 5, kind, 11);
                ptm::FeatureParams o;
                o.space = space;
                o.basis = basis;
                o.colourWeight = 0.7;
                o.canonical = false;
                const ptm::FeatureImage f = ptm::toFeatures(p, o);
                ASSERT_EQ(f.channels, p.planes());
                const ptm::Ptm back = ptm::fromFeatures(f, kind, o);
                for (std::size_t i = 0; i < p.data().size(); ++i) ASSERT_NEAR(back.data()[i], p.data()[i], 2e-6);
            }
}

TEST(Features, ColourWeightScalesTheColourDistance) {
    ptm::Ptm p(2, 1, ptm::PtmFormat::Lrgb);
    p.at(5, 0, 0) = p.at(5, 1, 0) = 1.0f;
    p.at(6, 0, 0) = 0.2f;
    p.at(6, 1, 0) = 0.7f;
    ptm::FeatureParams o;
    o.basis = Basis::Disk;
    o.colourWeight = 2.0;
    const ptm::FeatureImage f = ptm::toFeatures(p, o);
    const double d = f.plane(6)[1] - f.plane(6)[0];
    EXPECT_NEAR(d * d, 2.0 * std::numbers::pi * 0.25, 1e-5);  // weight · area · ΔR²
}

TEST(Features, CanonicalSplitGivesEqualVectorsForEqualAppearance) {
    ptm::Ptm p = randomPtm(6, 6, ptm::PtmFormat::Lrgb, 5);
    ptm::Ptm scaled = p;
    std::mt19937 rng(9);
    std::uniform_real_distribution<float> s(0.3f, 3.0f);
    for (std::size_t i = 0; i < p.pixelCount(); ++i) {
        const float k = s(rng);
        for (int c = 0; c < 6; ++c) scaled.plane(c)[i] *= k;
        for (int c = 6; c < 9; ++c) scaled.plane(c)[i] /= k;
    }
    for (ptm::FeatureSpace space : {ptm::FeatureSpace::Orthonormal, ptm::FeatureSpace::Appearance}) {
        ptm::FeatureParams o;
        o.space = space;
        const ptm::FeatureImage f1 = ptm::toFeatures(p, o), f2 = ptm::toFeatures(scaled, o);
        for (std::size_t i = 0; i < f1.data.size(); ++i) ASSERT_NEAR(f1.data[i], f2.data[i], 1e-4) << i;
    }
    // Canonical pixels have disk mean 1.
    const ptm::Ptm c = ptm::canonicalSplit(scaled);
    for (std::size_t i = 0; i < c.pixelCount(); ++i) {
        float a[6];
        for (int k = 0; k < 6; ++k) a[k] = c.plane(k)[i];
        EXPECT_NEAR(ptm::diskMean(a), 1.0, 1e-5);
    }
}

TEST(Features, CanonicalSplitLeavesBlackPixelsAlone) {
    ptm::Ptm p(1, 1, ptm::PtmFormat::Lrgb);  // all zero: mean 0
    p.at(6, 0, 0) = 0.5f;
    const ptm::Ptm c = ptm::canonicalSplit(p);
    for (int k = 0; k < 9; ++k) EXPECT_EQ(c.at(k, 0, 0), p.at(k, 0, 0));
    const ptm::FeatureImage f = ptm::toFeatures(p, {});
    for (float v : f.data) EXPECT_TRUE(std::isfinite(v));
}

TEST(Features, AppearanceSpaceIsColourTimesFunction) {
    ptm::Ptm p(1, 1, ptm::PtmFormat::Lrgb);
    const float a[6] = {0.1f, -0.2f, 0.05f, 0.3f, -0.1f, 0.9f};
    for (int k = 0; k < 6; ++k) p.at(k, 0, 0) = a[k];
    p.at(6, 0, 0) = 0.8f, p.at(7, 0, 0) = 0.4f, p.at(8, 0, 0) = 0.2f;
    ptm::FeatureParams o;
    o.space = ptm::FeatureSpace::Appearance;
    o.canonical = false;
    const ptm::FeatureImage f = ptm::toFeatures(p, o);
    ASSERT_EQ(f.channels, 18);
    const Coeffs b = ptm::toBasis(o.basis, Coeffs{a[0], a[1], a[2], a[3], a[4], a[5]});
    for (int c = 0; c < 3; ++c)
        for (int k = 0; k < 6; ++k) EXPECT_NEAR(f.plane(6 * c + k)[0], b[k] * p.at(6 + c, 0, 0), 1e-6);
    EXPECT_THROW(ptm::fromFeatures(f, ptm::PtmFormat::Lrgb, o), ptm::Error);
}

TEST(Features, BadInputIsAnError) {
    ptm::FeatureParams o;
    o.colourWeight = -1;
    EXPECT_THROW(ptm::toFeatures(randomPtm(2, 2, ptm::PtmFormat::Lrgb, 1), o), ptm::Error);
    o.colourWeight = 1;
    EXPECT_THROW(ptm::toFeatures(ptm::Ptm{}, o), ptm::Error);
    ptm::FeatureImage wrong(2, 2, 5);
    try {
        ptm::fromFeatures(wrong, ptm::PtmFormat::Lrgb, o);
        FAIL() << "expected ptm::Error";
    } catch (const ptm::Error& e) {
        EXPECT_NE(std::string(e.what()).find("5 channels"), std::string::npos) << e.what();
    }
}

}  // namespace
