// SPDX-License-Identifier: Apache-2.0
#include <gtest/gtest.h>

#include <cmath>

#include "ptm/error.hpp"
#include "ptm/render.hpp"

using namespace ptm;

namespace {

/// Uniform LRGB PTM with luminance a0..a5 and grey colour.
Ptm uniformPtm(const float a[6], float grey = 0.8f) {
    Ptm p(8, 8, PtmFormat::Lrgb);
    for (int i = 0; i < 6; ++i)
        for (std::size_t k = 0; k < p.pixelCount(); ++k) p.plane(i)[k] = a[i];
    for (int c = 0; c < 3; ++c)
        for (std::size_t k = 0; k < p.pixelCount(); ++k) p.plane(6 + c)[k] = grey;
    return p;
}

int pixel(const std::vector<std::uint8_t>& img, int size, int x, int y) { return img[(std::size_t(y) * size + x) * 3]; }

}  // namespace

// A matte PTM (L ~ lw = 1 - (lu^2 + lv^2)/2) on a sphere must look like a Lambertian sphere:
// bright where the normal faces the light, black on the far side.
TEST(RenderSphere, MattePtmShadesLikeLambert) {
    const float matte[6] = {-0.5f, -0.5f, 0, 0, 0, 1.0f};
    SphereRender opts;
    opts.size = 64;
    const auto img = renderSpherePtm(uniformPtm(matte), {1, 0, 0.2f}, opts).pixels;
    EXPECT_GT(pixel(img, 64, 60, 32), 150);                                      // right limb faces the light
    EXPECT_EQ(pixel(img, 64, 4, 32), 0);                                         // left limb faces away
    EXPECT_EQ(pixel(img, 64, 0, 0), int(std::lround(opts.background.x * 255)));  // outside the disc
}

// The PTM's local lighting: a surface brighter under light from texture-right (a3 > 0) seen under a
// frontal light is brighter on the sphere's left side (whose tangent points toward the camera) than on
// its right side; the conventional texture, with one lighting baked in, is symmetric.
TEST(RenderSphere, OppositeSidesSeeOppositeLights) {
    const float tilted[6] = {0, 0, 0, 0.4f, 0, 0.6f};
    const Ptm t = uniformPtm(tilted);
    SphereRender opts;
    opts.size = 64;
    const auto ptmImg = renderSpherePtm(t, {0, 0, 1}, opts).pixels;
    EXPECT_GT(pixel(ptmImg, 64, 8, 32), pixel(ptmImg, 64, 55, 32) + 40);
    const auto conventional = renderSphereConventional(t, {0, 0, 1}, {0, 0, 1}, opts).pixels;
    EXPECT_NEAR(pixel(conventional, 64, 8, 32), pixel(conventional, 64, 55, 32), 1);
}

TEST(RenderSphere, RejectsBadInput) {
    const float matte[6] = {0, 0, 0, 0, 0, 1};
    SphereRender opts;
    opts.size = 0;
    EXPECT_THROW(renderSpherePtm(uniformPtm(matte), {0, 0, 1}, opts), Error);
    EXPECT_THROW(renderSpherePtm(Ptm(), {0, 0, 1}), Error);
    EXPECT_THROW(renderSphereConventional(uniformPtm(matte), {1, 0, 0}, {0, 0, 1}), Error);
}
