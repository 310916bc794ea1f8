// SPDX-License-Identifier: Apache-2.0
// The demo's capture (ptm/render.hpp): a periodic pebble relief, the spiral of dome lights, and
// photographs with Lambertian shading and cast shadows, the same at every thread count.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "ptm/error.hpp"
#include "ptm/render.hpp"

namespace {

TEST(Relief, PebblesAreDeterministicAndVaryWithTheSeed) {
    const ptm::Relief a = ptm::pebbleRelief(48, 40, 7), b = ptm::pebbleRelief(48, 40, 7);
    ASSERT_EQ(a.heights.size(), 48u * 40u);
    ASSERT_EQ(a.albedo.size(), 48u * 40u * 3u);
    EXPECT_EQ(a.heights, b.heights);
    EXPECT_EQ(a.albedo, b.albedo);
    EXPECT_NE(a.heights, ptm::pebbleRelief(48, 40, 8).heights);
    float lowest = 1e9f, highest = -1e9f;
    for (float h : a.heights) lowest = std::min(lowest, h), highest = std::max(highest, h);
    EXPECT_GT(highest - lowest, 1.0f);  // a relief, not a plane
    for (float c : a.albedo) {
        ASSERT_GE(c, 0.0f);
        ASSERT_LE(c, 1.0f);
    }
    EXPECT_THROW(ptm::pebbleRelief(0, 4, 1), ptm::Error);
}

TEST(Relief, SpiralLightsAreUnitAndBetween20And80Degrees) {
    const auto lights = ptm::spiralDomeLights(50);
    ASSERT_EQ(lights.size(), 50u);
    for (const ptm::Vec3& l : lights) {
        EXPECT_NEAR(l.x * l.x + l.y * l.y + l.z * l.z, 1.0f, 1e-5f);
        const double elevation = std::asin(double(l.z)) * 180 / std::numbers::pi;
        EXPECT_GE(elevation, 20.0 - 1e-3);
        EXPECT_LE(elevation, 80.0 + 1e-3);
    }
}

TEST(Relief, AFlatReliefPhotographsAsLambert) {
    ptm::Relief flat{8, 6, std::vector<float>(48, 1.0f), std::vector<float>(48 * 3, 0.5f)};
    const ptm::Vec3 light = ptm::normalized({0.3f, 0.4f, 0.8f});
    const std::vector<std::uint8_t> photo = ptm::photographRelief(flat, light, 0.1f);
    ASSERT_EQ(photo.size(), 48u * 3u);
    const int expected = int(std::lround(0.5 * (0.1 + double(light.z)) * 255));
    for (std::uint8_t v : photo) EXPECT_NEAR(int(v), expected, 1);
    flat.albedo.pop_back();
    EXPECT_THROW(ptm::photographRelief(flat, light), ptm::Error);
}

TEST(Relief, GrazingLightCastsShadowsAndThreadsDoNotMatter) {
    const ptm::Relief relief = ptm::pebbleRelief(64, 64, 3);
    const ptm::Vec3 grazing = ptm::normalized({1.0f, 0.0f, 0.2f});
    const std::vector<std::uint8_t> one = ptm::photographRelief(relief, grazing, 0.0f, ptm::Exec{1, {}});
    EXPECT_EQ(one, ptm::photographRelief(relief, grazing, 0.0f, ptm::Exec{3, {}}));
    // Black pixels: turned from a grazing light or in the shadow of a pebble; far fewer lit from above.
    int shadowed = 0;
    for (std::size_t i = 0; i < one.size(); i += 3) shadowed += one[i] == 0 && one[i + 1] == 0 && one[i + 2] == 0;
    EXPECT_GT(shadowed, 0);
    const std::vector<std::uint8_t> overhead = ptm::photographRelief(relief, {0, 0, 1}, 0.0f);
    int dark = 0;
    for (std::size_t i = 0; i < overhead.size(); i += 3) dark += overhead[i] == 0 && overhead[i + 1] == 0;
    EXPECT_LT(dark, shadowed);
}

}  // namespace
