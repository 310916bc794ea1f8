// SPDX-License-Identifier: Apache-2.0
// Quilting: fast and brute-force searches give byte-identical outputs; results depend only on
// the seed (not the thread count); the map reproduces the output; seams, tiling, the verbatim
// rule and parameter errors behave as documented.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <initializer_list>
#include <set>

#include "bumpy_ptm.hpp"
#include "ptm/error.hpp"
#include "ptm/format.hpp"
#include "ptm/synth.hpp"
#include "search/search.hpp"
#include "test_data.hpp"

namespace {

using ptm::SynthesisParams;

const ptm::Ptm& example() {
    static const ptm::Ptm p = ptm::test::bumpyPtm(48, 40, 3, 0, 4.0f);
    return p;
}

SynthesisParams small(std::uint64_t seed) {
    SynthesisParams p;
    p.block = 12;
    p.overlap = 3;
    p.seed = seed;
    return p;
}

// Bitwise, so NaN payloads and -0 count too.
template <typename FloatVector>
bool sameBytes(const FloatVector& a, const FloatVector& b) {
    return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0;
}

void expectIdentical(const ptm::SynthesisResult& a, const ptm::SynthesisResult& b) {
    EXPECT_TRUE(sameBytes(a.ptm.data(), b.ptm.data()));
    EXPECT_EQ(a.map.sourceX, b.map.sourceX);
    EXPECT_EQ(a.map.sourceY, b.map.sourceY);
    EXPECT_TRUE(sameBytes(a.map.weight, b.map.weight));
}

struct Case {
    int w, h;
    ptm::SeamMode seam;
    bool tile, wrap, verbatim;
    std::uint64_t seed;
};

class FastVsBrute : public ::testing::TestWithParam<Case> {};

TEST_P(FastVsBrute, IdenticalOutputBytes) {
    const Case c = GetParam();
    SynthesisParams p = small(c.seed);
    p.seam = c.seam;
    p.tileable = c.tile;
    p.wrapExample = c.wrap;
    p.preventVerbatim = c.verbatim;
    p.search = ptm::SearchMode::Brute;
    const ptm::SynthesisResult brute = ptm::synthesize(example(), c.w, c.h, p);
    p.search = ptm::SearchMode::Fast;
    const ptm::SynthesisResult fast = ptm::synthesize(example(), c.w, c.h, p);
    expectIdentical(brute, fast);
    ASSERT_EQ(fast.stats.rejectedAtLevel.size(), std::size_t(ptm::detail::kBoundLevels));
    double accounted =
        fast.stats.fullDistanceFraction + fast.stats.rejectedByPartialDistance + fast.stats.rejectedBySpectralBound;
    for (double r : fast.stats.rejectedAtLevel) accounted += r;
    // Excluded candidates are neither rejected nor measured; each block's seeds are measured twice.
    EXPECT_LE(accounted, 1.0 + double(fast.stats.blocks * 16) / double(fast.stats.candidates));
    EXPECT_GT(fast.stats.rejectedBySpectralBound, 0.2);  // the default bound on an example this small
    EXPECT_TRUE(brute.stats.rejectedAtLevel.empty());
    EXPECT_LT(fast.stats.fullDistanceFraction, 0.5 * brute.stats.fullDistanceFraction);
}

INSTANTIATE_TEST_SUITE_P(Cases, FastVsBrute,
                         ::testing::Values(Case{64, 64, ptm::SeamMode::Cut, false, false, true, 0},
                                           Case{70, 53, ptm::SeamMode::Cut, false, false, true, 1},
                                           Case{64, 48, ptm::SeamMode::Blend, false, false, true, 2},
                                           Case{60, 60, ptm::SeamMode::Cut, true, false, true, 3},
                                           Case{57, 45, ptm::SeamMode::Blend, true, true, true, 4},
                                           Case{64, 64, ptm::SeamMode::Cut, false, true, false, 5},
                                           Case{50, 66, ptm::SeamMode::Cut, true, false, false, 6}));

// One thread's result (raster order) against other thread counts: the same bytes and statistics.
void expectSameAtThreadCounts(SynthesisParams p, int w, int h, std::initializer_list<int> threadCounts) {
    p.exec.threads = 1;
    const auto a = ptm::synthesize(example(), w, h, p);
    for (const int threads : threadCounts) {
        p.exec.threads = threads;
        const auto b = ptm::synthesize(example(), w, h, p);
        expectIdentical(a, b);
        EXPECT_EQ(ptm::encodePtm(a.ptm), ptm::encodePtm(b.ptm)) << threads << " threads";
        EXPECT_EQ(a.stats.rejectedAtLevel, b.stats.rejectedAtLevel);
        EXPECT_EQ(a.stats.rejectedBySpectralBound, b.stats.rejectedBySpectralBound);
        EXPECT_EQ(a.stats.candidates, b.stats.candidates);
        EXPECT_EQ(a.stats.fullDistanceFraction, b.stats.fullDistanceFraction);
        EXPECT_EQ(a.stats.meanAccepted, b.stats.meanAccepted);
    }
}

TEST(Synth, ThreadCountDoesNotChangeTheResult) {
    // 16: more threads than cores and than most regions' chunks
    expectSameAtThreadCounts(small(9), 64, 64, {3, 16});
}

// With several threads, blocks that do not overlap are placed at once (in waves); one thread
// places them in raster order. Overlaps above half the block make a block meet two or three
// blocks of the row above (waves further apart); tileable outputs also meet across the wrap.
struct ScheduleCase {
    int block, overlap;
    ptm::SeamMode seam;
    int feather;
    bool tile, wrap;
    ptm::SearchMode search;
    std::uint64_t seed;
};

class WavesMatchRasterOrder : public ::testing::TestWithParam<ScheduleCase> {};

TEST_P(WavesMatchRasterOrder, SameBytesAtAnyThreadCount) {
    const ScheduleCase c = GetParam();
    SynthesisParams p;
    p.block = c.block;
    p.overlap = c.overlap;
    p.seam = c.seam;
    p.feather = c.feather;
    p.tileable = c.tile;
    p.wrapExample = c.wrap;
    p.search = c.search;
    p.seed = c.seed;
    expectSameAtThreadCounts(p, 75, 61, {2, 16});
}

INSTANTIATE_TEST_SUITE_P(
    Cases, WavesMatchRasterOrder,
    ::testing::Values(ScheduleCase{12, 3, ptm::SeamMode::Cut, 0, false, false, ptm::SearchMode::Fast, 1},
                      ScheduleCase{12, 7, ptm::SeamMode::Cut, 0, false, false, ptm::SearchMode::Fast, 2},
                      ScheduleCase{12, 10, ptm::SeamMode::Blend, 0, false, true, ptm::SearchMode::Fast, 3},
                      ScheduleCase{12, 3, ptm::SeamMode::Cut, 2, true, false, ptm::SearchMode::Fast, 4},
                      ScheduleCase{10, 5, ptm::SeamMode::Cut, 0, true, true, ptm::SearchMode::Fast, 5},
                      ScheduleCase{16, 7, ptm::SeamMode::Blend, 0, true, false, ptm::SearchMode::Brute, 6},
                      ScheduleCase{8, 2, ptm::SeamMode::Cut, 1, false, false, ptm::SearchMode::Brute, 7}));

// Fast equals brute force at other block sizes and with several threads (waves).
TEST(Synth, FastEqualsBruteAtOtherBlockSizes) {
    for (const int block : {6, 16, 20}) {
        for (const bool tile : {false, true}) {
            SynthesisParams p;
            p.block = block;
            p.tileable = tile;
            p.seed = std::uint64_t(block) * 2 + tile;
            p.exec.threads = 2;
            p.search = ptm::SearchMode::Brute;
            const auto brute = ptm::synthesize(example(), 70, 58, p);
            p.search = ptm::SearchMode::Fast;
            const auto fast = ptm::synthesize(example(), 70, 58, p);
            SCOPED_TRACE("block " + std::to_string(block) + (tile ? " tileable" : ""));
            expectIdentical(brute, fast);
        }
    }
}

TEST(Synth, SeedSelectsTheResult) {
    const auto a = ptm::synthesize(example(), 64, 64, small(1));
    const auto b = ptm::synthesize(example(), 64, 64, small(1));
    const auto c = ptm::synthesize(example(), 64, 64, small(2));
    expectIdentical(a, b);
    EXPECT_NE(a.map.sourceX, c.map.sourceX);
}

TEST(Synth, OutputHasTheRequestedSizeAndKind) {
    const auto r = ptm::synthesize(example(), 71, 59, small(0));
    EXPECT_EQ(r.ptm.width(), 71);
    EXPECT_EQ(r.ptm.height(), 59);
    EXPECT_EQ(r.ptm.kind(), ptm::Kind::Lrgb);
    EXPECT_EQ(r.map.sourceX.size(), 71u * 59u);
    EXPECT_GT(r.stats.blocks, 1);
    EXPECT_GE(r.stats.meanAccepted, 1.0);
}

// Composed in the canonical split, handed out in the bounded one (basis.hpp).
TEST(Synth, CutOutputPixelsAreExamplePixelsAtTheirSourceInTheBoundedSplit) {
    const auto r = ptm::synthesize(example(), 64, 64, small(4));
    const ptm::Ptm canonical = ptm::boundedSplit(ptm::canonicalSplit(example()));
    for (int y = 0; y < 64; ++y)
        for (int x = 0; x < 64; ++x) {
            const std::size_t i = std::size_t(y) * 64 + x;
            ASSERT_EQ(r.map.weight[i], 1.0f);
            for (int c = 0; c < 9; ++c)
                ASSERT_EQ(r.ptm.at(c, x, y), canonical.at(c, r.map.sourceX[i], r.map.sourceY[i]));
        }
}

TEST(Synth, LrgbOutputColoursPeakAtOne) {
    const auto r = ptm::synthesize(example(), 64, 64, small(4));
    for (std::size_t i = 0; i < r.ptm.pixelCount(); ++i) {
        const float top = std::max({r.ptm.plane(6)[i], r.ptm.plane(7)[i], r.ptm.plane(8)[i]});
        if (top > 0) {
            ASSERT_NEAR(top, 1.0f, 1e-6f) << "pixel " << i;
        }
    }
}

TEST(Synth, MapReproducesTheSynthesis) {
    for (ptm::SeamMode seam : {ptm::SeamMode::Cut, ptm::SeamMode::Blend}) {
        SynthesisParams p = small(5);
        p.seam = seam;
        p.feather = seam == ptm::SeamMode::Cut ? 2 : 0;
        const auto r = ptm::synthesize(example(), 60, 52, p);
        const ptm::Ptm again = ptm::applySynthesisMap(r.map, example());
        EXPECT_TRUE(sameBytes(again.data(), r.ptm.data()));

        // An interleaved image holding each pixel's own coordinates: with the recipe it is merged
        // like the PTM; at fully-weighted pixels it returns exactly the map's source.
        std::vector<float> coords(std::size_t(example().width()) * example().height() * 2);
        for (int y = 0; y < example().height(); ++y)
            for (int x = 0; x < example().width(); ++x) {
                coords[(std::size_t(y) * example().width() + x) * 2] = float(x);
                coords[(std::size_t(y) * example().width() + x) * 2 + 1] = float(y);
            }
        const auto mapped = ptm::applySynthesisMap(r.map, coords, example().width(), example().height(), 2);
        int blended = 0;
        for (std::size_t i = 0; i < r.map.sourceX.size(); ++i) {
            if (r.map.weight[i] < 1.0f) {
                ++blended;
                EXPECT_GE(r.map.weight[i], 0.25f);
                continue;
            }
            ASSERT_EQ(mapped[2 * i], float(r.map.sourceX[i]));
            ASSERT_EQ(mapped[2 * i + 1], float(r.map.sourceY[i]));
        }
        EXPECT_GT(blended, 0) << "blend and feathered seams mix pixels";

        // Without the recipe, a map copies each pixel from its source.
        ptm::SynthesisMap plain = r.map;
        plain.blocks.clear();
        const auto looked = ptm::applySynthesisMap(plain, coords, example().width(), example().height(), 2);
        for (std::size_t i = 0; i < r.map.sourceX.size(); ++i) ASSERT_EQ(looked[2 * i], float(r.map.sourceX[i]));
    }
}

TEST(Synth, MapErrors) {
    const auto r = ptm::synthesize(example(), 48, 48, small(0));
    std::vector<float> img(10 * 10);
    EXPECT_THROW(ptm::applySynthesisMap(r.map, img, 10, 10, 1), ptm::Error);  // wrong example size
    EXPECT_THROW(ptm::applySynthesisMap(r.map, img, 10, 10, 2), ptm::Error);  // wrong buffer size
    ptm::SynthesisMap broken = r.map;
    broken.blocks.clear();
    broken.sourceX[5] = 1000;
    std::vector<float> full(std::size_t(example().width()) * example().height());
    EXPECT_THROW(ptm::applySynthesisMap(broken, full, example().width(), example().height(), 1), ptm::Error);
    broken = r.map;
    broken.blocks[1].srcX = -4;
    EXPECT_THROW(ptm::applySynthesisMap(broken, example()), ptm::Error);
}

// Mean squared feature difference between horizontally adjacent columns x and x+1 (mod width).
double columnJump(const ptm::FeatureImage& f, int x) {
    double s = 0;
    for (int c = 0; c < f.channels; ++c)
        for (int y = 0; y < f.height; ++y) {
            const double d =
                f.plane(c)[std::size_t(y) * f.width + x] - f.plane(c)[std::size_t(y) * f.width + (x + 1) % f.width];
            s += d * d;
        }
    return s / f.height;
}

TEST(Synth, TileableOutputWrapsWithoutASeam) {
    SynthesisParams p = small(3);
    p.tileable = true;
    const auto r = ptm::synthesize(example(), 66, 60, p);
    const ptm::FeatureImage f = ptm::toFeatures(r.ptm, {});
    double interior = 0;
    for (int x = 0; x < f.width - 1; ++x) interior += columnJump(f, x);
    interior /= (f.width - 1);
    // Across the wrap (last column -> first) the output is as continuous as inside.
    EXPECT_LT(columnJump(f, f.width - 1), 2.5 * interior);
    // The last column of blocks really wrote onto the first columns.
    bool wrapped = false;
    for (const auto& b : r.map.blocks) wrapped |= b.overlapRight > 0 && b.outX + p.block > r.map.canvasWidth;
    EXPECT_TRUE(wrapped);
}

TEST(Synth, VerbatimRuleExcludesContinuations) {
    SynthesisParams p = small(2);
    const auto r = ptm::synthesize(example(), 80, 80, p);
    const auto& blocks = r.map.blocks;
    int checked = 0;
    for (std::size_t k = 1; k < blocks.size(); ++k) {
        const auto& a = blocks[k - 1];
        const auto& b = blocks[k];
        if (b.outY != a.outY) continue;  // new row
        const int dx = (b.srcX - b.outX) - (a.srcX - a.outX), dy = (b.srcY - b.outY) - (a.srcY - a.outY);
        EXPECT_GT(std::max(std::abs(dx), std::abs(dy)), p.verbatimRadius);
        ++checked;
    }
    EXPECT_GT(checked, 10);
}

TEST(Synth, WithoutTheRuleContinuationsDominate) {
    // The paper's failure mode the rule prevents: with ε = 0 and no rule, the trivial
    // continuation (distance 0) wins whenever it exists, as in the first row (left overlaps only).
    SynthesisParams p = small(2);
    p.preventVerbatim = false;
    p.tolerance = 0;
    const auto r = ptm::synthesize(example(), 80, 80, p);
    int continuations = 0, pairs = 0;
    const int candidatesX = example().width() - p.block + 1;
    const auto& blocks = r.map.blocks;
    for (std::size_t k = 1; k < blocks.size(); ++k) {
        const auto& a = blocks[k - 1];
        const auto& b = blocks[k];
        if (a.outY != 0 || b.outY != 0 || a.srcX + (b.outX - a.outX) >= candidatesX) continue;  // no continuation
        ++pairs;
        continuations += b.srcX - b.outX == a.srcX - a.outX && b.srcY == a.srcY;
    }
    EXPECT_GE(pairs, 3);
    EXPECT_EQ(continuations, pairs);
}

TEST(Synth, RgbPtmsAndOtherSpaces) {
    ptm::Ptm rgb(40, 40, ptm::Kind::Rgb);
    const ptm::Ptm& l = example();
    for (int c = 0; c < 3; ++c)
        for (int k = 0; k < 6; ++k)
            for (int y = 0; y < 40; ++y)
                for (int x = 0; x < 40; ++x) rgb.at(6 * c + k, x, y) = l.at(k, x, y) * l.at(6 + c, x, y);
    SynthesisParams p = small(1);
    p.search = ptm::SearchMode::Brute;
    const auto brute = ptm::synthesize(rgb, 50, 50, p);
    p.search = ptm::SearchMode::Fast;
    const auto fast = ptm::synthesize(rgb, 50, 50, p);
    EXPECT_EQ(fast.ptm.kind(), ptm::Kind::Rgb);
    expectIdentical(brute, fast);
    for (ptm::FeatureSpace space : {ptm::FeatureSpace::Raw, ptm::FeatureSpace::Appearance}) {
        p.features.space = space;
        p.features.basis = ptm::Basis::Legendre;
        EXPECT_EQ(ptm::synthesize(example(), 50, 50, p).ptm.width(), 50);
    }
}

TEST(Synth, ProgressAndCancellation) {
    SynthesisParams p = small(0);
    int calls = 0;
    double last = 0;
    p.exec.progress = [&](double f) {
        ++calls;
        EXPECT_GE(f, last);
        last = f;
        return true;
    };
    const auto r = ptm::synthesize(example(), 60, 60, p);
    EXPECT_EQ(calls, r.stats.blocks);
    EXPECT_DOUBLE_EQ(last, 1.0);
    p.exec.progress = [](double f) { return f < 0.3; };
    EXPECT_THROW(ptm::synthesize(example(), 60, 60, p), ptm::Cancelled);
}

void expectParamError(int w, int h, const SynthesisParams& p, const std::string& field) {
    try {
        ptm::synthesize(example(), w, h, p);
        FAIL() << "expected ptm::Error for " << field;
    } catch (const ptm::Error& e) {
        EXPECT_EQ(e.field(), field) << e.what();
    }
}

TEST(Synth, ParameterErrors) {
    SynthesisParams p = small(0);
    p.block = 41;
    expectParamError(100, 100, p, "block");  // larger than the 48x40 example
    p = small(0);
    p.overlap = 12;
    expectParamError(100, 100, p, "overlap");
    p.overlap = -1;
    expectParamError(100, 100, p, "overlap");
    // Tileable: the last block would overlap its neighbour and the first block by more than itself
    // (searched, this once left no candidate to pick; now a parameter error).
    p = small(0);
    p.block = 10;
    p.tileable = true;
    for (const int overlap : {6, 7}) {
        p.overlap = overlap;
        for (const ptm::SearchMode search : {ptm::SearchMode::Fast, ptm::SearchMode::Brute}) {
            p.search = search;
            expectParamError(75, 61, p, "overlap");
        }
    }
    p.overlap = 5;
    EXPECT_EQ(ptm::synthesize(example(), 75, 61, p).ptm.width(), 75);
    p = small(0);
    expectParamError(11, 100, p, "size");
    expectParamError(1 << 17, 100, p, "size");
    expectParamError(20000, 20000, p, "size");
    p.tolerance = std::nan("");
    expectParamError(100, 100, p, "tolerance");
    p = small(0);
    p.errorFloor = -1;
    expectParamError(100, 100, p, "errorFloor");
    p = small(0);
    p.feather = -2;
    expectParamError(100, 100, p, "feather");
    p = small(0);
    p.features.colourWeight = std::numeric_limits<double>::infinity();
    expectParamError(100, 100, p, "colourWeight");
    ptm::Ptm bad = example();
    bad.at(3, 5, 7) = std::numeric_limits<float>::quiet_NaN();
    try {
        ptm::synthesize(bad, 64, 64, small(0));
        FAIL();
    } catch (const ptm::Error& e) {
        EXPECT_NE(std::string(e.what()).find("(5, 7)"), std::string::npos) << e.what();
    }
    EXPECT_THROW(ptm::synthesize(ptm::Ptm{}, 64, 64, small(0)), ptm::Error);
}

TEST(Synth, DefaultOverlapIsASixthOfTheBlock) {
    SynthesisParams p;
    p.block = 24;
    const auto r = ptm::synthesize(example(), 64, 64, p);
    ASSERT_GT(r.map.blocks.size(), 1u);
    EXPECT_EQ(r.map.blocks[1].overlapLeft, 4);
}

TEST(Synth, RealTabletCropFastEqualsBrute) {
    PTMKIT_REQUIRE_DATA(path, "ptm/tablet1.ptm");
    const ptm::Ptm tablet = ptm::readPtm(path);
    ptm::Ptm crop(64, 64, tablet.kind());
    for (int c = 0; c < crop.planes(); ++c)
        for (int y = 0; y < 64; ++y)
            for (int x = 0; x < 64; ++x) crop.at(c, x, y) = tablet.at(c, 200 + x, 200 + y);
    SynthesisParams p;
    p.block = 16;
    p.overlap = 3;
    p.search = ptm::SearchMode::Brute;
    const auto brute = ptm::synthesize(crop, 96, 96, p);
    p.search = ptm::SearchMode::Fast;
    const auto fast = ptm::synthesize(crop, 96, 96, p);
    expectIdentical(brute, fast);
    EXPECT_GT(fast.stats.rejectedBySpectralBound, 0.2);
    EXPECT_LT(fast.stats.fullDistanceFraction, 0.1);
}

}  // namespace
