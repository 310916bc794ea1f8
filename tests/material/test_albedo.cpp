// SPDX-License-Identifier: Apache-2.0
// albedoMap: the colour of a PTM with the light taken out, by the peak, the mean over the disk of
// lights, or a frontal light; clamped to [0, 1], the same at every thread count.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <vector>

#include "ptm/material.hpp"
#include "ptm/relight.hpp"
#include "ptm_test/synthetic.hpp"

namespace {

using ptm::AlbedoMethod;
using ptm::Kind;

// A dome-shaped luminance peaking at (0.2, -0.1) with value 0.8: L = 0.8 - (u - 0.2)² - (v + 0.1)².
constexpr std::array<float, 6> kDome{-1.0f, -1.0f, 0.0f, 0.4f, -0.2f, 0.8f - 0.04f - 0.01f};

TEST(Albedo, PeakIsTheLuminanceMaximumTimesTheColour) {
    std::array<float, 9> c{};
    std::copy(kDome.begin(), kDome.end(), c.begin());
    c[6] = 0.5f, c[7] = 1.0f, c[8] = 0.25f;
    const std::vector<float> rgb = ptm::albedoMap(ptm_test::onePixel(c), AlbedoMethod::Peak);
    ASSERT_EQ(rgb.size(), 3u);
    EXPECT_NEAR(rgb[0], 0.5f * 0.8f, 1e-5f);
    EXPECT_NEAR(rgb[1], 1.0f * 0.8f, 1e-5f);
    EXPECT_NEAR(rgb[2], 0.25f * 0.8f, 1e-5f);
}

TEST(Albedo, MeanIsTheAverageOverTheDiskOfLights) {
    std::array<float, 9> c{};
    std::copy(kDome.begin(), kDome.end(), c.begin());
    c[6] = c[7] = c[8] = 1.0f;
    const float mean = ptm::albedoMap(ptm_test::onePixel(c), AlbedoMethod::Mean)[0];
    // The polynomial's average over the unit disk, by a fine grid of the disk.
    double sum = 0;
    int n = 0;
    for (int i = -400; i <= 400; ++i)
        for (int j = -400; j <= 400; ++j) {
            const float u = i / 400.0f, v = j / 400.0f;
            if (u * u + v * v > 1) continue;
            sum += ptm::evalPolynomial(kDome.data(), u, v), ++n;
        }
    EXPECT_NEAR(mean, sum / n, 1e-3);
    EXPECT_NEAR(mean, 0.25f * (kDome[0] + kDome[1]) + kDome[5], 1e-6f);
}

TEST(Albedo, RgbEvaluatesEveryColourAtTheLuminancePeak) {
    // R and B share the dome; G is a constant 0.3: the peak is where the luminance peaks.
    std::array<float, 18> c{};
    for (int k = 0; k < 6; ++k) c[k] = c[12 + k] = kDome[k];
    c[6 + 5] = 0.3f;
    const std::vector<float> rgb = ptm::albedoMap(ptm_test::onePixel(c), AlbedoMethod::Peak);
    EXPECT_NEAR(rgb[0], 0.8f, 1e-4f);
    EXPECT_NEAR(rgb[1], 0.3f, 1e-6f);
    EXPECT_NEAR(rgb[2], 0.8f, 1e-4f);
}

TEST(Albedo, FrontIsTheClampedFrontalRelight) {
    const ptm::Ptm p = ptm_test::randomPtm(17, 11, Kind::Lrgb, 5);
    const std::vector<float> front = ptm::albedoMap(p, AlbedoMethod::Front);
    const std::vector<float> relit = ptm::relightFloat(p, {0, 0, 1});
    ASSERT_EQ(front.size(), relit.size());
    for (std::size_t i = 0; i < front.size(); ++i) EXPECT_EQ(front[i], std::clamp(relit[i], 0.0f, 1.0f)) << i;
}

TEST(Albedo, ValuesAreClampedAndIndependentOfThreads) {
    for (Kind kind : {Kind::Lrgb, Kind::Rgb})
        for (AlbedoMethod method : {AlbedoMethod::Peak, AlbedoMethod::Mean, AlbedoMethod::Front}) {
            const ptm::Ptm p = ptm_test::randomPtm(101, 230, kind, 9);  // clamps at 0 and at 1 somewhere
            const std::vector<float> one = ptm::albedoMap(p, method, ptm::Exec{1, {}});
            EXPECT_EQ(one, ptm::albedoMap(p, method, ptm::Exec{3, {}}));
            ASSERT_EQ(one.size(), p.pixelCount() * 3);
            bool low = false, high = false;
            for (float v : one) {
                ASSERT_GE(v, 0.0f);
                ASSERT_LE(v, 1.0f);
                low = low || v == 0.0f, high = high || v == 1.0f;
            }
            if (method != AlbedoMethod::Mean) {
                EXPECT_TRUE(low || high);
            }
        }
}

}  // namespace
