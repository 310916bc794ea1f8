// SPDX-License-Identifier: Apache-2.0
// The packed-pixel split behind fast interleaved relighting: layout detection (only views whose
// pixels are exactly a permutation of their planes qualify) and the vector transposes against
// the plain definition, for block counts with and without a scalar tail.

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <limits>
#include <numeric>
#include <random>
#include <vector>

#include "ptm/relight.hpp"
#include "relight/deinterleave.hpp"
#include "relight/relight_internal.hpp"
#include "ptm_test/synthetic.hpp"

using namespace ptm;
using ptm::detail::PackedPixels;
using ptm::detail::packedPixels;

namespace {

template <int P>
void expectSplitMatchesDefinition() {
    // 16-pixel blocks plus tails of every length: 0..47 pixels.
    for (int n = 0; n < 48; ++n) {
        std::vector<float> src(static_cast<std::size_t>(P * n));
        std::iota(src.begin(), src.end(), 0.0f);  // element e holds e: any misplacement shows
        std::vector<float> dst(static_cast<std::size_t>(P * n), -1.0f);
        float* rows[P];
        for (int c = 0; c < P; ++c) rows[c] = dst.data() + std::size_t(c) * n;
        ptm::detail::splitPixels<P>(src.data(), n, rows);
        for (int c = 0; c < P; ++c)
            for (int i = 0; i < n; ++i) ASSERT_EQ(rows[c][i], float(P * i + c)) << "P " << P << " n " << n;
    }
}

}  // namespace

TEST(Deinterleave, SplitsNineAndEighteenChannels) {
    expectSplitMatchesDefinition<9>();
    expectSplitMatchesDefinition<18>();
}

TEST(Deinterleave, RecognisesPermutedPackedPixels) {
    std::mt19937 rng(5);
    for (PtmFormat kind : {PtmFormat::Lrgb, PtmFormat::Rgb}) {
        const int planes = planeCount(kind);
        std::vector<float> data(std::size_t(4 * planes + 3) * 3);
        std::vector<int> order(static_cast<std::size_t>(planes));
        for (int trial = 0; trial < 5; ++trial) {
            std::iota(order.begin(), order.end(), 0);
            std::shuffle(order.begin(), order.end(), rng);
            const CoeffView v = CoeffView::interleaved(data.data(), 4, 3, kind, planes, 4 * planes + 3, order.data());
            PackedPixels pk;
            ASSERT_TRUE(packedPixels(v, pk));
            EXPECT_EQ(pk.data, data.data());
            for (int q = 0; q < planes; ++q) EXPECT_EQ(pk.channel[q], order[std::size_t(q)]);
        }
    }
}

TEST(Deinterleave, RejectsViewsThatAreNotPacked) {
    const Ptm p = ptm::test::randomPtm(5, 2, PtmFormat::Lrgb, 1);
    PackedPixels pk;
    EXPECT_FALSE(packedPixels(CoeffView::of(p), pk));  // planar
    // An extra (alpha) channel per pixel: the stride is not the plane count.
    EXPECT_FALSE(packedPixels(ptm::test::interleaveBgr(p, 1).view(p), pk));
    std::vector<float> data(9 * 10);
    CoeffView v = CoeffView::interleaved(data.data(), 5, 2, PtmFormat::Lrgb, 9, 45);
    ASSERT_TRUE(packedPixels(v, pk));
    CoeffView twice = v;  // plane 8 reads channel 7 too: channel 8 is not covered
    twice.base[8] = twice.base[7];
    EXPECT_FALSE(packedPixels(twice, pk));
    CoeffView apart = v;  // one plane in another array, stride 9 all the same
    std::vector<float> other(9 * 10);
    apart.base[4] = other.data();
    EXPECT_FALSE(packedPixels(apart, pk));
}

TEST(Deinterleave, FallbackViewsStillRelightLikePlanar) {
    // A stride-9 view whose planes do not form one block goes through the generic gather.
    const Ptm p = ptm::test::randomPtm(70, 3, PtmFormat::Lrgb, 9);
    const auto il = ptm::test::interleaveBgr(p, 0, 0);
    std::vector<float> plane4(std::size_t(9) * 70 * 3);
    for (int y = 0; y < 3; ++y)
        for (int x = 0; x < 70; ++x) plane4[std::size_t(9 * (y * 70 + x))] = p.at(4, x, y);
    CoeffView v = il.view(p);
    v.base[4] = plane4.data();
    PackedPixels pk;
    ASSERT_FALSE(packedPixels(v, pk));
    std::vector<std::uint8_t> out(p.pixelCount() * 3);
    relight(v, {0.2f, 0.4f, 0.8f}, {}, RgbBuffer<std::uint8_t>{out.data(), 3 * 70});
    EXPECT_EQ(out, relight8(p, {0.2f, 0.4f, 0.8f}).pixels);
}

namespace {

// `p` packed into rows of `planes` channels in the given order (order[plane] = channel), rows
// padded with poison; relit through the packed view for three lights, RGB and BGR, bytes and
// floats, and compared with the planar Ptm's output.
void expectPackedRelightEqualsPlanar(const Ptm& p, const std::vector<int>& order) {
    const int w = p.width(), h = p.height(), planes = p.planes();
    const std::ptrdiff_t rowStride = std::ptrdiff_t(w) * planes + 5;
    std::vector<float> data(static_cast<std::size_t>(rowStride * h), -99.0f);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            for (int q = 0; q < planes; ++q)
                data[std::size_t(y * rowStride + x * planes + order[std::size_t(q)])] = p.at(q, x, y);
    const CoeffView v = CoeffView::interleaved(data.data(), w, h, p.kind(), planes, rowStride, order.data());
    PackedPixels pk;
    ASSERT_TRUE(packedPixels(v, pk));
    for (Vec3 light : {Vec3{0, 0, 1}, Vec3{-0.6f, 0.3f, 0.5f}, Vec3{0.2f, -0.1f, -0.7f}}) {
        const auto want8 = relight8(p, light).pixels;
        const auto wantF = relightFloat(p, light);
        for (bool bgr : {false, true}) {
            std::vector<std::uint8_t> got8(want8.size());
            std::vector<float> gotF(wantF.size());
            relight(v, light, {}, RgbBuffer<std::uint8_t>{got8.data(), 3 * w, bgr});
            relight(v, light, {}, RgbBuffer<float>{gotF.data(), 3 * w, bgr});
            for (std::size_t i = 0; i < p.pixelCount(); ++i)
                for (int c = 0; c < 3; ++c) {
                    const std::size_t from = 3 * i + std::size_t(bgr ? 2 - c : c);
                    ASSERT_EQ(got8[3 * i + c], want8[from]) << w << "x" << h << " pixel " << i << " bgr " << bgr;
                    ASSERT_EQ(gotF[3 * i + c], wantF[from]) << w << "x" << h << " pixel " << i << " bgr " << bgr;
                }
        }
    }
}

// NaN and infinite coefficients among random ones (p has >= 3 rows and columns).
void poison(Ptm& p) {
    const int w = p.width();
    p.plane(5)[3] = std::numeric_limits<float>::quiet_NaN();
    p.plane(0)[w + 1] = std::numeric_limits<float>::infinity();
    p.plane(p.planes() - 1)[2 * w + 2] = -std::numeric_limits<float>::infinity();
}

}  // namespace

TEST(Deinterleave, PackedRelightEqualsPlanarForAnyOrderAndOutput) {
    // Widths with only a tail, only whole 16-pixel blocks, and both; any channel order.
    std::mt19937 rng(21);
    for (PtmFormat kind : {PtmFormat::Lrgb, PtmFormat::Rgb})
        for (int w : {5, 32, 53}) {
            Ptm p = ptm::test::randomPtm(w, 4, kind, unsigned(w));
            poison(p);
            std::vector<int> order(static_cast<std::size_t>(p.planes()));
            std::iota(order.begin(), order.end(), 0);
            std::shuffle(order.begin(), order.end(), rng);
            expectPackedRelightEqualsPlanar(p, order);
        }
}

TEST(Deinterleave, FusedLrgbKernelEqualsPlanarForEveryColourOrder) {
    // a0..a5 in channels 0..5 (the OpenCV layout) takes the fused AVX-512 kernel: every colour
    // order, odd and even heights, widths with and without a tail.
    for (int w : {16, 37, 64})
        for (int h : {3, 4}) {
            Ptm p = ptm::test::randomPtm(w, h, PtmFormat::Lrgb, unsigned(w * h));
            poison(p);
            std::vector<int> order{0, 1, 2, 3, 4, 5, 6, 7, 8};
            do {
                expectPackedRelightEqualsPlanar(p, order);
            } while (std::next_permutation(order.begin() + 6, order.end()));
        }
}

TEST(Deinterleave, FusedRgbKernelEqualsPlanarForEveryGroupOrder) {
    // Each colour's a0..a5 in one group of six channels (the OpenCV layout: groups B, G, R) takes
    // the fused kernel too: every group order, widths with and without a tail.
    for (int w : {16, 37, 64}) {
        Ptm p = ptm::test::randomPtm(w, 3, PtmFormat::Rgb, unsigned(w));
        poison(p);
        std::array<int, 3> groups{0, 1, 2};
        do {
            std::vector<int> order(18);
            for (int q = 0; q < 18; ++q) order[std::size_t(q)] = 6 * groups[std::size_t(q / 6)] + q % 6;
            expectPackedRelightEqualsPlanar(p, order);
        } while (std::next_permutation(groups.begin(), groups.end()));
    }
}

TEST(Deinterleave, FusedBandedRowsEqualPlanar) {
    // A packed view bigger than kBandedBytes relights kBands rows far apart in lockstep:
    // 1030 columns (a 6-pixel tail); 461 and 463 rows (LRGB), 233 and 235 (RGB) leave 1 and 3
    // rows after the bands. The OpenCV orders: colours (LRGB) or colour groups (RGB) as B, G, R.
    const int w = 1030;
    for (PtmFormat kind : {PtmFormat::Lrgb, PtmFormat::Rgb})
        for (int h : kind == PtmFormat::Lrgb ? std::vector<int>{461, 463} : std::vector<int>{233, 235}) {
            Ptm p = ptm::test::randomPtm(w, h, kind, unsigned(h));
            ASSERT_GT(std::size_t(w) * h * std::size_t(p.planes()) * sizeof(float), ptm::detail::kBandedBytes);
            ASSERT_NE(h % ptm::detail::kBands, 0);
            poison(p);
            const std::array<int, 18> bgr = ptm::test::interleaveBgr(p).order;
            expectPackedRelightEqualsPlanar(p, std::vector<int>(bgr.begin(), bgr.begin() + p.planes()));
        }
}

TEST(Deinterleave, FusedBandedRowsDoNotDependOnTheThreadCount) {
    // The bands' work rows are chunked like image rows: 1, 2 and 3 threads write the same bytes.
    const int w = 1030;
    for (PtmFormat kind : {PtmFormat::Lrgb, PtmFormat::Rgb}) {
        const int h = kind == PtmFormat::Lrgb ? 463 : 235;
        const Ptm p = ptm::test::randomPtm(w, h, kind, 5);
        const ptm::test::Interleaved packed = ptm::test::interleaveBgr(p);
        const CoeffView v = packed.view(p);
        ASSERT_GT(std::size_t(w) * h * std::size_t(p.planes()) * sizeof(float), ptm::detail::kBandedBytes);
        std::vector<std::uint8_t> first;
        for (int threads : {1, 2, 3}) {
            std::vector<std::uint8_t> got(p.pixelCount() * 3);
            Exec exec;
            exec.threads = threads;
            relight(v, {0.3f, -0.2f, 0.9f}, {}, RgbBuffer<std::uint8_t>{got.data(), 3 * w}, exec);
            if (first.empty())
                first = got;
            else
                EXPECT_EQ(got, first) << threads << " threads";
        }
    }
}
