// SPDX-License-Identifier: Apache-2.0
// The relight kernels at every SIMD level this CPU runs (simd::ForceLevel), in one process:
// each path (planar, packed in lockstep bands, strided gather, streamed float, row tails) gives
// the bytes of the scalar level and of the plain reference loop.

#include <gtest/gtest.h>

#include <cstdint>
#include <cstdlib>
#include <vector>

#include "ptm/relight.hpp"
#include "ptm/simd.hpp"
#include "relight/reference.hpp"
#include "relight/relight_internal.hpp"
#include "ptm_test/synthetic.hpp"
#include "simd/simd.hpp"
#include "ptm_test/simd_levels.hpp"

using namespace ptm;
using ptm::test::supportedLevels;

namespace {

template <class T>
std::vector<T> relightAt(simd::Level level, const CoeffView& v, bool bgr, Vec3 light) {
    simd::ForceLevel force(level);
    // 64-byte aligned rows (a multiple of 16 floats or bytes), so large float outputs stream.
    const std::ptrdiff_t stride = (3 * std::ptrdiff_t(v.width) + 63) / 64 * 64;
    std::vector<T> out(std::size_t(stride) * std::size_t(v.height) + 64, T(7));
    T* base = out.data();
    while (reinterpret_cast<std::uintptr_t>(base) % 64) ++base;
    relight(v, light, {}, RgbBuffer<T>{base, stride, bgr}, Exec{2, {}});
    return {base, base + stride * v.height};
}

template <class T>
std::vector<T> referenceOf(const CoeffView& v, bool bgr, Vec3 light) {
    const std::ptrdiff_t stride = (3 * std::ptrdiff_t(v.width) + 63) / 64 * 64;
    std::vector<T> out(std::size_t(stride) * std::size_t(v.height), T(7));
    detail::relightReference(v, light, RgbBuffer<T>{out.data(), stride, bgr});
    return out;
}

// Every level against the reference (and so against each other), both output types.
void expectEveryLevelEqualsReference(const CoeffView& v, bool bgr, const char* what) {
    const Vec3 light{0.3f, -0.2f, 0.9f};
    const auto ref8 = referenceOf<std::uint8_t>(v, bgr, light);
    const auto refF = referenceOf<float>(v, bgr, light);
    for (simd::Level level : supportedLevels()) {
        EXPECT_EQ(relightAt<std::uint8_t>(level, v, bgr, light), ref8) << what << " 8-bit at " << simd::name(level);
        EXPECT_EQ(relightAt<float>(level, v, bgr, light), refF) << what << " float at " << simd::name(level);
    }
}

}  // namespace

TEST(SimdLevels, LevelsAreOrderedAndScalarAlwaysRuns) {
    EXPECT_TRUE(simd::supported(simd::Level::Scalar));
    for (int l = 1; l < simd::kLevels; ++l) {
        if (simd::supported(simd::Level(l))) {
            EXPECT_TRUE(simd::supported(simd::Level(l - 1)));
        }
    }
    {
        simd::ForceLevel force(simd::Level::Scalar);
        EXPECT_STREQ(simdLevel(), "scalar");
        EXPECT_EQ(std::string(simdSummary()).rfind("scalar (available:", 0), 0u);
    }
    EXPECT_STREQ(simdLevel(), simd::name(simd::active()));
    std::printf("simd: %s\n", simdSummary().c_str());
}

TEST(SimdLevels, PlanarEqualsTheReferenceAtEveryLevel) {
    for (PtmFormat kind : {PtmFormat::Lrgb, PtmFormat::Rgb})
        for (int width : {1, 15, 16, 37, 250})
            for (bool bgr : {false, true}) {
                const Ptm p = test::randomPtm(width, 9, kind, unsigned(width));
                expectEveryLevelEqualsReference(CoeffView::of(p), bgr,
                                                kind == PtmFormat::Lrgb ? "planar lrgb" : "planar rgb");
            }
}

TEST(SimdLevels, PackedAndStridedEqualTheReferenceAtEveryLevel) {
    for (PtmFormat kind : {PtmFormat::Lrgb, PtmFormat::Rgb})
        for (int extra : {0, 1}) {  // 0: packed (split / fused), 1: an extra channel (gathered)
            const Ptm p = test::randomPtm(61, 7, kind, 3);
            const test::Interleaved in = test::interleaveBgr(p, extra);
            expectEveryLevelEqualsReference(in.view(p), true, extra ? "strided" : "packed");
        }
}

TEST(SimdLevels, LargeViewsEqualTheReferenceAtEveryLevel) {
    // Beyond kBandedBytes: packed rows run in lockstep bands; float output of this size streams.
    const int w = 700, h = 701;
    ASSERT_GT(std::size_t(w) * h * 9 * sizeof(float), detail::kBandedBytes);
    const Ptm p = test::randomPtm(w, h, PtmFormat::Lrgb, 11);
    expectEveryLevelEqualsReference(CoeffView::of(p), false, "large planar");
    const test::Interleaved in = test::interleaveBgr(p, 0, 0);
    expectEveryLevelEqualsReference(in.view(p), true, "large packed");
}

TEST(SimdLevels, SplitsPixelsAtEveryLevel) {
    for (simd::Level level : supportedLevels()) {
        simd::ForceLevel force(level);
        const auto& k = detail::relightKernels();
        for (int P : {9, 18})
            for (int n : {0, 5, 16, 47}) {
                std::vector<float> src(std::size_t(P * n)), dst(std::size_t(P * n), -1.0f);
                for (std::size_t i = 0; i < src.size(); ++i) src[i] = float(i);
                std::vector<float*> rows(static_cast<std::size_t>(P));
                for (int c = 0; c < P; ++c) rows[std::size_t(c)] = dst.data() + std::size_t(c) * n;
                (P == 9 ? k.split9 : k.split18)(src.data(), n, rows.data());
                for (int c = 0; c < P; ++c)
                    for (int i = 0; i < n; ++i)
                        ASSERT_EQ(rows[std::size_t(c)][i], float(P * i + c))
                            << simd::name(level) << " P " << P << " n " << n;
            }
    }
}
