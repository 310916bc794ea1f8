// SPDX-License-Identifier: Apache-2.0
// HSH synthesis: the engine on 27- and 12-channel examples, exactness of the fast search,
// thread independence, the map, the byte grid of the output, and bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "ptm/error.hpp"
#include "ptm/format.hpp"
#include "ptm/synth.hpp"
#include "ptm_test/test_data.hpp"
#include "ptm_test/temp_dir.hpp"

using namespace ptm;

namespace {

// A textured HSH example on a byte grid (as every .rti read from a file is).
Rti makeExample(int w, int h, int terms) {
    Rti r;
    r.width = w, r.height = h, r.bands = 3, r.terms = terms;
    r.coeffs.resize(std::size_t(w) * h * 3 * terms);
    r.scale.assign(std::size_t(terms), 2.0f), r.bias.assign(std::size_t(terms), -1.0f);
    for (int b = 0; b < 3; ++b)
        for (int t = 0; t < terms; ++t)
            for (int y = 0; y < h; ++y)
                for (int x = 0; x < w; ++x) {
                    const double v =
                        0.5 + 0.45 * std::sin(0.37 * x + 0.11 * y * (t + 1) + b) * std::cos(0.23 * y - 0.05 * x * t);
                    const int byte = int(std::lround(std::clamp(v, 0.0, 1.0) * 255));
                    r.coeffs[std::size_t(b * terms + t) * w * h + std::size_t(y) * w + x] =
                        float(byte) / 255.0f * 2.0f - 1.0f;
                }
    return r;
}

SynthesisParams params(int block, std::uint64_t seed) {
    SynthesisParams p;
    p.block = block;
    p.seed = seed;
    return p;
}

}  // namespace

TEST(SynthRti, FastSearchPicksExactlyWhatBruteForcePicks) {
    for (int terms : {9, 4}) {
        const Rti ex = makeExample(56, 44, terms);
        for (int variant = 0; variant < 3; ++variant) {
            SynthesisParams p = params(16, 11 + variant);
            if (variant == 1) p.seam = SeamMode::Blend, p.tolerance = 0.0;
            if (variant == 2) p.tileable = true, p.feather = 2;
            const RtiSynthesisResult fast = synthesize(ex, 72, 60, p);
            p.search = SearchMode::Brute;
            const RtiSynthesisResult brute = synthesize(ex, 72, 60, p);
            EXPECT_EQ(encodeRti(fast.rti), encodeRti(brute.rti)) << terms << " " << variant;
            EXPECT_EQ(fast.rti.coeffs, brute.rti.coeffs) << terms << " " << variant;
            EXPECT_GT(fast.stats.rejectedBySpectralBound + fast.stats.rejectedByPartialDistance, 0.0);
            EXPECT_EQ(fast.rti.terms, terms);
            EXPECT_EQ(fast.rti.width, 72);
            EXPECT_EQ(fast.rti.height, 60);
        }
    }
}

TEST(SynthRti, ThreadCountDoesNotChangeTheResult) {
    const Rti ex = makeExample(48, 48, 9);
    SynthesisParams p = params(12, 5);
    p.exec.threads = 1;
    const RtiSynthesisResult one = synthesize(ex, 64, 64, p);
    p.exec.threads = 2;
    EXPECT_EQ(one.rti.coeffs, synthesize(ex, 64, 64, p).rti.coeffs);
    p.seed = 6;
    EXPECT_NE(one.rti.coeffs, synthesize(ex, 64, 64, p).rti.coeffs);  // the seed matters
}

TEST(SynthRti, CutSeamsCopyExamplePixelsAndTheFileIsLossless) {
    const Rti ex = makeExample(40, 40, 9);
    const RtiSynthesisResult r = synthesize(ex, 70, 50, params(12, 3));
    const std::size_t n = r.rti.pixelCount();
    ASSERT_EQ(r.map.sourceX.size(), n);
    for (std::size_t i = 0; i < n; ++i) {
        ASSERT_EQ(r.map.weight[i], 1.0f);
        const std::size_t s = std::size_t(r.map.sourceY[i]) * 40 + std::size_t(r.map.sourceX[i]);
        for (int c = 0; c < 27; ++c)
            ASSERT_EQ(r.rti.coeffs[std::size_t(c) * n + i], ex.coeffs[std::size_t(c) * 1600 + s]);
    }
    // The map applied to the coefficients (interleaved) repeats the synthesis.
    std::vector<float> interleaved(1600 * 27);
    for (std::size_t i = 0; i < 1600; ++i)
        for (int c = 0; c < 27; ++c) interleaved[i * 27 + c] = ex.coeffs[std::size_t(c) * 1600 + i];
    const auto applied = applySynthesisMap(r.map, interleaved, 40, 40, 27);
    for (std::size_t i = 0; i < n; ++i)
        for (int c = 0; c < 27; ++c) ASSERT_EQ(applied[i * 27 + c], r.rti.coeffs[std::size_t(c) * n + i]);
    // The output keeps the example's byte grid: written and read back unchanged.
    EXPECT_EQ(r.rti.scale, ex.scale);
    const ::ptm::test::TempDir dir("synth-rti");
    writeRti((dir / "o.rti").string(), r.rti);
    EXPECT_EQ(readRti((dir / "o.rti").string()).coeffs, r.rti.coeffs);
    std::filesystem::remove_all(dir);
}

TEST(SynthRti, BadInputIsRejected) {
    const Rti ex = makeExample(20, 20, 4);
    EXPECT_THROW(synthesize(ex, 64, 64, params(32, 0)), Error);  // block larger than the example
    EXPECT_THROW(synthesize(ex, 8, 8, params(12, 0)), Error);    // output smaller than a block
    Rti broken = ex;
    broken.coeffs.pop_back();
    EXPECT_THROW(synthesize(broken, 32, 32, params(8, 0)), Error);
    EXPECT_THROW(synthesize(Rti{}, 32, 32, params(8, 0)), Error);
    Rti nan = ex;
    nan.coeffs[17] = NAN;
    EXPECT_THROW(synthesize(nan, 32, 32, params(8, 0)), Error);
}

TEST(SynthRti, RealVaseFastEqualsBrute) {
    PTMKIT_REQUIRE_DATA(path, "rti/vase.rti");
    const Rti full = readRti(path);
    // A 128x128 crop through the vase (brute force on the whole example takes a minute).
    Rti vase = full;
    vase.width = vase.height = 128;
    vase.coeffs.resize(128 * 128 * 27);
    for (int c = 0; c < 27; ++c)
        for (int y = 0; y < 128; ++y)
            for (int x = 0; x < 128; ++x)
                vase.coeffs[std::size_t(c) * 128 * 128 + std::size_t(y) * 128 + x] =
                    full.plane(c / 9, c % 9)[std::size_t(y + 170) * full.width + std::size_t(x + 96)];
    SynthesisParams p = params(24, 1);
    const RtiSynthesisResult fast = synthesize(vase, 96, 96, p);
    p.search = SearchMode::Brute;
    EXPECT_EQ(fast.rti.coeffs, synthesize(vase, 96, 96, p).rti.coeffs);
}
