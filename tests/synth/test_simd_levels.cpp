// Synthesis at every SIMD level this CPU runs (simd::ForceLevel), in one process: the search's
// kernels (FFT, cross spectrum, overlap distance) and the composition are built without FMA
// contraction, so the fast search at every level writes the same file as at the scalar level
// and as brute force.
#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

#include "bumpy_ptm.hpp"
#include "ptm/format.hpp"
#include "ptm/synth.hpp"
#include "simd/simd.hpp"

using namespace ptm;

namespace {

struct Output {
    std::vector<std::uint8_t> file;  // the PTM as written (encodePtm)
    std::vector<float> coefficients;
    std::vector<std::int32_t> sourceX, sourceY;
};

Output synthesizeAt(simd::Level level, const Ptm& example, SearchMode search, bool tileable) {
    simd::ForceLevel force(level);
    SynthesisParams p;
    p.block = 16;
    p.overlap = 4;
    p.seed = 7;
    p.search = search;
    p.tileable = tileable;
    p.seam = SeamMode::Blend;  // the composition blends, not only copies
    const SynthesisResult r = synthesize(example, 90, 75, p);
    return {encodePtm(r.ptm), std::vector<float>(r.ptm.data().begin(), r.ptm.data().end()),
            r.map.sourceX, r.map.sourceY};
}

void expectSame(const Output& a, const Output& b, const char* what) {
    EXPECT_EQ(a.file, b.file) << what;
    EXPECT_EQ(a.coefficients, b.coefficients) << what;
    EXPECT_EQ(a.sourceX, b.sourceX) << what;
    EXPECT_EQ(a.sourceY, b.sourceY) << what;
}

}  // namespace

TEST(SimdLevels, SynthesisIsIdenticalAtEveryLevelAndToBruteForce) {
    const Ptm example = test::bumpyPtm(64, 56, 3, 0, 4.0f);
    for (const bool tileable : {false, true}) {
        const Output brute = synthesizeAt(simd::Level::Scalar, example, SearchMode::Brute, tileable);
        const Output scalar = synthesizeAt(simd::Level::Scalar, example, SearchMode::Fast, tileable);
        ASSERT_FALSE(scalar.file.empty());
        expectSame(scalar, brute, "scalar fast vs brute");
        int levels = 0;
        for (int l = 1; l < simd::kLevels; ++l) {
            if (!simd::supported(simd::Level(l))) continue;
            ++levels;
            SCOPED_TRACE(simd::name(simd::Level(l)));
            expectSame(synthesizeAt(simd::Level(l), example, SearchMode::Fast, tileable), scalar, "fast vs scalar");
            expectSame(synthesizeAt(simd::Level(l), example, SearchMode::Brute, tileable), brute, "brute vs scalar");
        }
        if (levels == 0) GTEST_LOG_(INFO) << "only the scalar level is available: nothing to compare it with";
    }
}
