// SPDX-License-Identifier: Apache-2.0
// The material maps of a PTM and the glTF encoders.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <string>

#include "ptm/error.hpp"
#include "ptm/fit.hpp"
#include "ptm/height.hpp"
#include "ptm/material.hpp"
#include "ptm/relight.hpp"
#include "ptm/synth.hpp"
#include "ptm_test/relief.hpp"
#include "ptm_test/synthetic.hpp"

namespace {

ptm::Ptm fitted(const ::ptm::test::ReliefCapture& cap) {
    std::vector<ptm::ImageView> views;
    for (const auto& photo : cap.photos)
        views.push_back(ptm::ImageView::packed(photo.data(), cap.width, cap.height, 3, ptm::SampleType::U8));
    return ptm::fitPtm(views, cap.lights);
}

TEST(Material, MapsOfARenderedLambertianRelief) {
    const auto cap = ::ptm::test::reliefCapture(64, 64, 45, 11);
    const ptm::Ptm p = fitted(cap);
    const ptm::MaterialMaps m = ptm::computeMaterial(p);
    ASSERT_EQ(m.baseColour.size(), 3u * 64 * 64);
    double colourError = 0, shadedError = 0;
    const auto front = ptm::relightFloat(p, {0, 0, 1});
    for (std::size_t i = 0; i < m.baseColour.size(); ++i) {
        colourError += std::abs(m.baseColour[i] - cap.albedo[i]);
        shadedError += std::abs(front[i] - cap.albedo[i]);
    }
    colourError /= double(m.baseColour.size());
    shadedError /= double(m.baseColour.size());
    EXPECT_LT(colourError, 0.03);               // the shading is divided out...
    EXPECT_LT(colourError, 0.5 * shadedError);  // ...unlike in the head-on rendering
    EXPECT_EQ(m.normals, ptm::computeNormals(p));
    double roughness = 0;
    for (float r : m.roughness) roughness += r;
    EXPECT_GT(roughness / double(m.roughness.size()), 0.85);  // matte
    for (float o : m.occlusion) ASSERT_TRUE(o >= 0 && o <= 1);
    const auto e = ::ptm::test::reliefError(64, 64, cap.heights, m.heights);
    EXPECT_GT(e.correlation, 0.98);
}

TEST(Material, SharperLobesAreSmoother) {
    // A pixel facing up, its lobe 1 - s (u² + v²): the sharper (larger s), the lower the roughness.
    auto roughnessOf = [](float s) {
        const ptm::Ptm p = ::ptm::test::onePixel(std::array<float, 9>{-s, -s, 0, 0, 0, 1, 0.5f, 0.5f, 0.5f});
        return ptm::computeMaterial(p).roughness[0];
    };
    EXPECT_GT(roughnessOf(0.5f), 0.95f);
    EXPECT_LT(roughnessOf(8.0f), 0.6f);
    EXPECT_LT(roughnessOf(40.0f), roughnessOf(8.0f));
}

TEST(Material, OcclusionOfAPit) {
    std::vector<float> z(21 * 21, 0.0f);
    EXPECT_EQ(ptm::reliefOcclusion(21, 21, z, false), std::vector<float>(z.size(), 1.0f));
    for (int y = 0; y < 21; ++y)
        for (int x = 0; x < 21; ++x)
            z[y * 21 + x] = float(-8 * std::exp(-((x - 10) * (x - 10) + (y - 10) * (y - 10)) / 18.0));
    const auto ao = ptm::reliefOcclusion(21, 21, z, false);
    EXPECT_LT(ao[10 * 21 + 10], 0.8f);
    EXPECT_GT(ao[0], ao[10 * 21 + 10]);
}

TEST(Material, TileableInputGivesTileableMaps) {
    const auto cap = ::ptm::test::reliefCapture(96, 80, 45, 12, true);
    ptm::MaterialParams params;
    params.periodic = true;
    const ptm::MaterialMaps m = ptm::computeMaterial(fitted(cap), params);
    EXPECT_LE(ptm::seamStepRatio(96, 80, 1, m.heights), 1.5);
    EXPECT_LE(ptm::seamStepRatio(96, 80, 1, m.occlusion), 1.5);
    EXPECT_LE(ptm::seamStepRatio(96, 80, 3, m.baseColour), 1.5);
}

TEST(Material, AllBlackPtmIsAnError) {
    const ptm::Ptm black(8, 8, ptm::PtmFormat::Lrgb);
    try {
        ptm::computeMaterial(black);
        ADD_FAILURE() << "an all-black PTM was accepted";
    } catch (const ptm::Error& e) {
        EXPECT_NE(std::string(e.what()).find("no pixel reflects light"), std::string::npos);
    }
    const ptm::Ptm p = ::ptm::test::smoothPtm(8, 8, ptm::PtmFormat::Lrgb);
    const std::vector<std::uint8_t> none(64, 0);
    ptm::MaterialParams params;
    params.mask = none;
    EXPECT_THROW(ptm::computeMaterial(p, params), ptm::Error);
}

TEST(Gltf, JsonNamesTheTexturesAndTheGeometry) {
    ptm::GltfMaterial g;
    g.name = "stone \"1\"";
    g.width = 300, g.height = 100;
    g.baseColourUri = "a.png", g.normalUri = "n.png", g.ormUri = "o.png", g.heightUri = "h.png";
    const std::string json = ptm::encodeMaterialGltf(g);
    for (const char* part :
         {"\"version\":\"2.0\"", "\"uri\":\"a.png\"", "\"uri\":\"n.png\"", "\"uri\":\"o.png\"",
          "\"heightTexture\":\"h.png\"", "\"name\":\"stone \\\"1\\\"\"", "\"TANGENT\":2",
          "\"min\":[-0.5,0,-0.1669921875]", "\"metallicFactor\":0", "data:application/octet-stream;base64,"})
        EXPECT_NE(json.find(part), std::string::npos) << part;
    g.tiled = true;
    EXPECT_NE(ptm::encodeMaterialGltf(g).find("\"max\":[1,0,0.3330078125]"), std::string::npos);
    g.normalUri.clear();
    EXPECT_THROW(ptm::encodeMaterialGltf(g), ptm::Error);
}

TEST(Gltf, GlbChunks) {
    ptm::GltfMaterial g;
    g.baseColourPng = {1, 2, 3}, g.normalPng = {4, 5, 6, 7, 8}, g.ormPng = {9};
    const auto glb = ptm::encodeMaterialGlb(g);
    auto u32 = [&](std::size_t at) {
        std::uint32_t v;
        std::memcpy(&v, &glb[at], 4);
        return v;
    };
    EXPECT_EQ(u32(0), 0x46546C67u);
    EXPECT_EQ(u32(4), 2u);
    EXPECT_EQ(u32(8), glb.size());
    const std::uint32_t jsonLength = u32(12);
    EXPECT_EQ(jsonLength % 4, 0u);
    EXPECT_EQ(u32(16), 0x4E4F534Au);
    const std::string json(glb.begin() + 20, glb.begin() + 20 + jsonLength);
    EXPECT_NE(json.find("\"mimeType\":\"image/png\""), std::string::npos);
    const std::size_t bin = 20 + jsonLength;
    EXPECT_EQ(u32(bin + 4), 0x004E4942u);
    EXPECT_EQ(u32(bin) % 4, 0u);
    EXPECT_EQ(bin + 8 + u32(bin), glb.size());
    // The normal texture's bytes sit where its buffer view says: after the geometry (204 bytes)
    // and the base colour (3 bytes at 204, padded to 208).
    EXPECT_NE(json.find("{\"buffer\":0,\"byteOffset\":208,\"byteLength\":5}"), std::string::npos);
    EXPECT_EQ(glb[bin + 8 + 208], 4);
    g.ormPng.clear();
    EXPECT_THROW(ptm::encodeMaterialGlb(g), ptm::Error);
}

}  // namespace

namespace {

TEST(Material, SynthesizedTileGivesTileableMaps) {
    // A --tile synthesis wraps; its maps (periodic height and occlusion) wrap too: the step across
    // the seam within 1.5 x the mean step inside, for every map.
    const ptm::Ptm example = ::ptm::test::bumpyPtm(64, 64, 5);
    ptm::SynthesisParams sp;
    sp.block = 24;
    sp.tileable = true;
    sp.seed = 4;
    const ptm::Ptm tile = ptm::synthesize(example, 96, 96, sp).ptm;
    ptm::MaterialParams params;
    params.periodic = true;
    const ptm::MaterialMaps m = ptm::computeMaterial(tile, params);
    EXPECT_LE(ptm::seamStepRatio(96, 96, 1, m.heights), 1.5);
    EXPECT_LE(ptm::seamStepRatio(96, 96, 3, m.normals), 1.5);
    EXPECT_LE(ptm::seamStepRatio(96, 96, 3, m.baseColour), 1.5);
    EXPECT_LE(ptm::seamStepRatio(96, 96, 1, m.roughness), 1.5);
    EXPECT_LE(ptm::seamStepRatio(96, 96, 1, m.occlusion), 1.5);
    // Without periodic integration the same tile's height has a seam.
    const ptm::MaterialMaps open = ptm::computeMaterial(tile);
    EXPECT_GT(ptm::seamStepRatio(96, 96, 1, open.heights), ptm::seamStepRatio(96, 96, 1, m.heights));
}

}  // namespace
