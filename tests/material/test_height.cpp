// SPDX-License-Identifier: Apache-2.0
// Height from normals: least squares with real or periodic borders, masks, the robust variant,
// the seam measure, the PLY mesh; and the normals' relief targets on rendered captures.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>
#include <string>

#include "ptm/error.hpp"
#include "ptm/fit.hpp"
#include "ptm/height.hpp"
#include "ptm/relight.hpp"
#include "ptm_test/relief.hpp"

namespace {

using ptm::HeightParams;
using ptm::integrateNormals;

TEST(Height, TrueNormalsGiveTheRelief) {
    const auto cap = ::ptm::test::reliefCapture(80, 60, 0, 3);
    const auto z = integrateNormals(cap.width, cap.height, cap.normals);
    const auto e = ::ptm::test::reliefError(cap.width, cap.height, cap.heights, z);
    EXPECT_GT(e.correlation, 0.999);
    EXPECT_LT(e.rmsFraction, 0.03);  // the discretisation of the slopes
}

TEST(Height, PeriodicReliefWithPeriodicBorders) {
    const auto cap = ::ptm::test::reliefCapture(96, 80, 0, 4, true);
    HeightParams p;
    p.periodic = true;
    const auto z = integrateNormals(cap.width, cap.height, cap.normals, p);
    const auto e = ::ptm::test::reliefError(cap.width, cap.height, cap.heights, z);
    EXPECT_LT(e.rmsFraction, 0.03);
    EXPECT_LE(ptm::seamStepRatio(cap.width, cap.height, 1, z), 1.5);
    EXPECT_LE(ptm::seamStepRatio(cap.width, cap.height, 3, cap.normals), 1.5);
    // The same relief without wrap-around has real borders: still the relief, but not tileable
    // in general for a non-periodic one.
    const auto open = ::ptm::test::reliefCapture(96, 80, 0, 4, false);
    EXPECT_GT(ptm::seamStepRatio(open.width, open.height, 3, open.normals), 1.5);
}

TEST(Height, MaskedPixelsDoNotCount) {
    auto cap = ::ptm::test::reliefCapture(64, 64, 0, 5);
    std::vector<std::uint8_t> mask(cap.heights.size(), 1);
    std::mt19937 rng(1);
    std::uniform_real_distribution<float> d(-1, 1);
    for (int y = 20; y < 40; ++y)
        for (int x = 10; x < 30; ++x) {
            const std::size_t i = std::size_t(y) * 64 + x;
            mask[i] = 0;
            const float v[3] = {d(rng), d(rng), 0.3f};  // nonsense where the mask is off
            std::memcpy(&cap.normals[3 * i], v, sizeof v);
        }
    HeightParams p;
    p.mask = mask;
    const auto z = integrateNormals(64, 64, cap.normals, p);
    const auto unmasked = integrateNormals(64, 64, cap.normals);
    // Compare inside the mask only.
    std::vector<float> t, zm, zu;
    for (std::size_t i = 0; i < mask.size(); ++i)
        if (mask[i]) t.push_back(cap.heights[i]), zm.push_back(z[i]), zu.push_back(unmasked[i]);
    auto err = [&](const std::vector<float>& e) {  // 1-row "image": a best-fit line along the list
        return ::ptm::test::reliefError(int(t.size()), 1, t, e).rmsFraction;
    };
    EXPECT_LT(err(zm), 0.06);
    EXPECT_GT(err(zu), 2 * err(zm));
}

TEST(Height, RobustVariantResistsOutliers) {
    auto cap = ::ptm::test::reliefCapture(64, 64, 0, 6);
    std::mt19937 rng(2);
    std::uniform_int_distribution<std::size_t> pick(0, cap.heights.size() - 1);
    for (int k = 0; k < 200; ++k) {  // 5 % of the pixels: shadow- or highlight-like wrong normals
        const std::size_t i = pick(rng);
        cap.normals[3 * i] = 0.9f, cap.normals[3 * i + 1] = -0.2f, cap.normals[3 * i + 2] = 0.39f;
    }
    const auto plain = integrateNormals(64, 64, cap.normals);
    HeightParams p;
    p.robust = true;
    const auto robust = integrateNormals(64, 64, cap.normals, p);
    const double ePlain = ::ptm::test::reliefError(64, 64, cap.heights, plain).rmsFraction;
    const double eRobust = ::ptm::test::reliefError(64, 64, cap.heights, robust).rmsFraction;
    EXPECT_LT(eRobust, 0.5 * ePlain) << ePlain << " " << eRobust;
    EXPECT_LT(eRobust, 0.08);
}

TEST(Height, TinyImagesAndDeterminism) {
    const std::vector<float> up(3 * 1, 0.0f);
    std::vector<float> one{0, 0, 1};
    EXPECT_EQ(integrateNormals(1, 1, one), std::vector<float>{0.0f});
    const auto cap = ::ptm::test::reliefCapture(33, 17, 0, 8);
    HeightParams p;
    p.robust = true;
    EXPECT_EQ(integrateNormals(33, 17, cap.normals, p, ptm::Exec{1, {}}),
              integrateNormals(33, 17, cap.normals, p, ptm::Exec{3, {}}));
    // A periodic side of 2 pixels: a constant slope along x cannot wrap, so the least-squares relief
    // has both columns level; with real borders it is the ramp.
    std::vector<float> tilted;
    for (int i = 0; i < 2 * 17; ++i) tilted.insert(tilted.end(), {-0.6f, 0.0f, 0.8f});  // dz/dx = 0.75
    HeightParams wrap;
    wrap.periodic = true;
    const auto cycle = integrateNormals(2, 17, tilted, wrap);
    for (int y = 0; y < 17; ++y) EXPECT_NEAR(cycle[y * 2], cycle[y * 2 + 1], 1e-5);
    const auto ramp = integrateNormals(2, 17, tilted);
    for (int y = 0; y < 17; ++y) EXPECT_NEAR(ramp[y * 2 + 1] - ramp[y * 2], 0.75, 1e-4);
}

TEST(Height, BadInput) {
    const std::vector<float> n(3 * 4, 0.0f);
    EXPECT_THROW(integrateNormals(0, 4, n), ptm::Error);
    EXPECT_THROW(integrateNormals(2, 3, n), ptm::Error);  // wrong size
    HeightParams p;
    const std::vector<std::uint8_t> none(4, 0), shortMask(3, 1);
    p.mask = none;
    try {
        integrateNormals(2, 2, n, p);
        ADD_FAILURE() << "an empty mask was accepted";
    } catch (const ptm::Error& e) {
        EXPECT_NE(std::string(e.what()).find("mask"), std::string::npos);
    }
    p.mask = shortMask;
    EXPECT_THROW(integrateNormals(2, 2, n, p), ptm::Error);
    std::vector<float> nan(3 * 4, std::nanf(""));
    EXPECT_THROW(integrateNormals(2, 2, nan), ptm::Error);  // no usable normal
    ptm::Exec cancel{1, [](double) { return false; }};
    const auto cap = ::ptm::test::reliefCapture(16, 16, 0, 9);
    p = {};
    p.robust = true;
    EXPECT_THROW(integrateNormals(16, 16, cap.normals, p, cancel), ptm::Cancelled);
}

TEST(HeightMesh, PlyLayout) {
    const std::vector<float> z(5 * 4, 1.5f);
    const auto ply = ptm::encodeHeightPly(5, 4, z, 2);
    const std::string text(ply.begin(), ply.end());
    // Columns 0, 2, 4 and rows 0, 2, 3: 9 vertices, 2 * 2 * 2 triangles.
    EXPECT_NE(text.find("element vertex 9\n"), std::string::npos);
    EXPECT_NE(text.find("element face 8\n"), std::string::npos);
    const std::size_t body = text.find("end_header\n") + 11;
    EXPECT_EQ(ply.size(), body + 9 * 12 + 8 * 13);
    float v[3];
    std::memcpy(v, &ply[body + 12 * 8], 12);  // the last vertex: column 4, bottom row (y = 0)
    EXPECT_EQ(v[0], 4.0f);
    EXPECT_EQ(v[1], 0.0f);
    EXPECT_EQ(v[2], 1.5f);
    std::vector<std::uint8_t> mask(20, 1);
    mask[0] = 0;  // the top-left vertex: its cell goes
    const auto maskedPly = ptm::encodeHeightPly(5, 4, z, 2, mask);
    const std::string masked(maskedPly.begin(), maskedPly.end());
    EXPECT_NE(masked.find("element face 6\n"), std::string::npos);
    EXPECT_THROW(ptm::encodeHeightPly(5, 4, z, 0), ptm::Error);
    EXPECT_THROW(ptm::encodeHeightPly(5, 5, z, 1), ptm::Error);
}

// The normals' targets: a fitted PTM of a rendered relief (45 lights), integrated, within
// correlation 0.98 and RMS 15 % of the relief once a best-fit plane is removed; the
// polynomial's peak alone misses the RMS target (too flat). Measured figures: bench/RESULTS.md.
struct ReliefCase {
    bool castShadows;
    double minElevation, maxElevation;
};

class NormalsRelief : public ::testing::TestWithParam<ReliefCase> {};

TEST_P(NormalsRelief, IntegratedNormalsMeetTheTargets) {
    const ReliefCase c = GetParam();
    const auto cap = ::ptm::test::reliefCapture(96, 96, 45, 7, false, c.castShadows, c.minElevation, c.maxElevation);
    std::vector<ptm::ImageView> views;
    for (const auto& photo : cap.photos)
        views.push_back(ptm::ImageView::packed(photo.data(), 96, 96, 3, ptm::SampleType::U8));
    const ptm::Ptm p = ptm::fitPtm(views, cap.lights);
    const auto e = ::ptm::test::reliefError(96, 96, cap.heights, integrateNormals(96, 96, ptm::computeNormals(p)));
    EXPECT_GE(e.correlation, 0.98);
    EXPECT_LE(e.rmsFraction, 0.15);
    std::vector<float> peak(3 * 96 * 96);
    for (int i = 0; i < 96 * 96; ++i) {
        float a[6];
        for (int k = 0; k < 6; ++k) a[k] = p.plane(k)[i];
        const ptm::Vec3 n = ptm::polynomialNormal(a);
        peak[3 * i] = n.x, peak[3 * i + 1] = n.y, peak[3 * i + 2] = n.z;
    }
    const auto ePeak = ::ptm::test::reliefError(96, 96, cap.heights, integrateNormals(96, 96, peak));
    EXPECT_GT(ePeak.rmsFraction, e.rmsFraction + 0.05);
    std::printf("relief error: lambertianNormal corr %.4f rms %.3f; polynomialNormal corr %.4f rms %.3f\n",
                e.correlation, e.rmsFraction, ePeak.correlation, ePeak.rmsFraction);
}

INSTANTIATE_TEST_SUITE_P(Captures, NormalsRelief,
                         ::testing::Values(ReliefCase{false, 20, 80}, ReliefCase{true, 20, 80},
                                           ReliefCase{true, 10, 65}, ReliefCase{false, 35, 88}));

}  // namespace
