// SPDX-License-Identifier: Apache-2.0
// Default relighting: light mapping, hand-computed pixels, clamping and rounding, the strided
// path against the planar one, thread-count independence, the reference loop, bad input.

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <string>
#include <tuple>
#include <vector>

#include "ptm/error.hpp"
#include "ptm/relight.hpp"
#include "relight/reference.hpp"
#include "ptm_test/synthetic.hpp"

using namespace ptm;
using ptm::test::onePixel;

namespace {

// LRGB pixel with L(lu, lv) = 0.25 lu^2 + 0.5 lv^2 + 0.125 lu lv + 0.5 lu - 0.25 lv + 0.5: every
// value below is exact in binary, so the expectations are exact.
constexpr std::array<float, 9> kPixel{0.25f, 0.5f, 0.125f, 0.5f, -0.25f, 0.5f, 0.5f, 0.25f, 0.75f};

std::vector<std::uint8_t> relightOne8(const Ptm& p, Vec3 light, const RelightParams& params = {}) {
    return relight8(p, light, params).pixels;
}

}  // namespace

TEST(LightToUV, NormalisesAboveTheHorizon) {
    const LightUV above = lightToUV({3, 0, 4});
    EXPECT_FLOAT_EQ(above.lu, 0.6f);
    EXPECT_FLOAT_EQ(above.lv, 0.0f);
    const LightUV horizon = lightToUV({0, -2, 0});  // on the horizon: the unit circle
    EXPECT_FLOAT_EQ(horizon.lu, 0.0f);
    EXPECT_FLOAT_EQ(horizon.lv, -1.0f);
}

TEST(LightToUV, ExtrapolatesBelowTheHorizon) {
    const LightUV below = lightToUV({3, 4, -5});  // z = -1/sqrt(2): radius 1 + 1/sqrt(2) along (0.6, 0.8)
    const float r = 1.0f + std::sqrt(0.5f);
    EXPECT_NEAR(below.lu, 0.6f * r, 1e-6f);
    EXPECT_NEAR(below.lv, 0.8f * r, 1e-6f);
    // Continuous across z = 0.
    const LightUV a = lightToUV({1, 1, 1e-4f}), b = lightToUV({1, 1, -1e-4f});
    EXPECT_NEAR(a.lu, b.lu, 2e-4f);
    EXPECT_NEAR(a.lv, b.lv, 2e-4f);
    // Straight down: the documented limit along +x.
    const LightUV down = lightToUV({0, 0, -7});
    EXPECT_FLOAT_EQ(down.lu, 2.0f);
    EXPECT_FLOAT_EQ(down.lv, 0.0f);
}

TEST(LightToUV, RejectsZeroAndNonFinite) {
    const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
    for (Vec3 bad : {Vec3{0, 0, 0}, Vec3{nan, 0, 1}, Vec3{0, inf, 1}, Vec3{0, 0, -inf}}) {
        try {
            (void)lightToUV(bad);
            ADD_FAILURE() << "accepted a bad light";
        } catch (const Error& e) {
            EXPECT_EQ(e.field(), "light");
        }
    }
}

TEST(Relight, LrgbHandComputedPixel) {
    const Ptm p = onePixel(kPixel);
    // Light +x: lu = 1, lv = 0, L = 0.25 + 0.5 + 0.5 = 1.25.
    const auto f = relightFloat(p, {1, 0, 0});
    EXPECT_EQ(f, (std::vector<float>{0.625f, 0.3125f, 0.9375f}));
    // 159.375 -> 159, 79.6875 -> 80, 239.0625 -> 239.
    EXPECT_EQ(relightOne8(p, {1, 0, 0}), (std::vector<std::uint8_t>{159, 80, 239}));
    // Light +y: L = 0.5 - 0.25 + 0.5 = 0.75 -> 0.375, 0.1875, 0.5625.
    EXPECT_EQ(relightFloat(p, {0, 5, 0}), (std::vector<float>{0.375f, 0.1875f, 0.5625f}));
    // Straight on: L = a5 = 0.5.
    EXPECT_EQ(relightOne8(p, {0, 0, 1}), (std::vector<std::uint8_t>{64, 32, 96}));
}

TEST(Relight, ClampsAfterTheMultiply) {
    // L = 1.25 > 1 and colour 0.5 < 1: 0.625 (clamping L first would give 0.5 -> 128).
    auto c = kPixel;
    c[7] = 0.9f;  // 0.9 * 1.25 > 1 -> clamped to 1
    const Ptm p = onePixel(c);
    EXPECT_EQ(relightOne8(p, {1, 0, 0}), (std::vector<std::uint8_t>{159, 255, 239}));
    EXPECT_EQ(relightFloat(p, {1, 0, 0})[1], 1.0f);
    // Negative L clamps to 0.
    const Ptm dark = onePixel(std::array<float, 9>{0, 0, 0, -1, 0, 0.5f, 1, 1, 1});
    EXPECT_EQ(relightOne8(dark, {1, 0, 0}), (std::vector<std::uint8_t>{0, 0, 0}));
}

TEST(Relight, RoundsHalfUp) {
    // colour * L = 0.5 exactly: 127.5 rounds up to 128; just below rounds down.
    std::array<float, 9> c{0, 0, 0, 0, 0, 1.0f, 0.5f, std::nextafter(0.5f, 0.0f), 1.0f};
    EXPECT_EQ(relightOne8(onePixel(c), {0, 0, 1}), (std::vector<std::uint8_t>{128, 127, 255}));
    // Every float colour whose product with 255 is exactly k + 0.5 rounds to k + 1, including the
    // even k that round-half-to-even would send down.
    int evenChecked = 0;
    for (int k = 0; k < 255; ++k) {
        const float nearest = float((k + 0.5) / 255.0);
        for (float v : {std::nextafter(nearest, 0.0f), nearest, std::nextafter(nearest, 1.0f)}) {
            if (v * 255.0f != float(k) + 0.5f) continue;
            c = {0, 0, 0, 0, 0, 1.0f, v, v, v};
            EXPECT_EQ(relightOne8(onePixel(c), {0, 0, 1})[0], k + 1) << "k = " << k;
            evenChecked += k % 2 == 0;
        }
    }
    EXPECT_GT(evenChecked, 10);
}

TEST(Relight, BelowTheHorizonUsesTheExtrapolatedUV) {
    const Ptm p = onePixel(kPixel);
    // (1, 0, -1)/sqrt 2 maps to lu = 1 + 1/sqrt 2, lv = 0: the same as relighting at that (lu, lv).
    const float lu = 1.0f + std::sqrt(0.5f);
    const float L = 0.25f * lu * lu + 0.5f * lu + 0.5f;
    const auto f = relightFloat(p, {1, 0, -1});
    EXPECT_NEAR(f[0], std::min(1.0f, 0.5f * L), 1e-6f);
    EXPECT_NEAR(f[1], std::min(1.0f, 0.25f * L), 1e-6f);
    EXPECT_NEAR(f[2], std::min(1.0f, 0.75f * L), 1e-6f);
}

TEST(Relight, RgbKindHandComputedPixel) {
    std::array<float, 18> c{};
    c[rgbCoeffPlane(0, 5)] = 0.5f;   // R = 0.5
    c[rgbCoeffPlane(1, 3)] = 0.5f;   // G = 0.5 lu
    c[rgbCoeffPlane(2, 0)] = 0.25f;  // B = 0.25 lu^2 + 2 lv
    c[rgbCoeffPlane(2, 4)] = 2.0f;
    const Ptm p = onePixel(c);
    EXPECT_EQ(relightOne8(p, {1, 0, 0}), (std::vector<std::uint8_t>{128, 128, 64}));
    EXPECT_EQ(relightFloat(p, {0, 1, 0}), (std::vector<float>{0.5f, 0.0f, 1.0f}));  // B = 2 clamps
}

TEST(Relight, WritesBgrAndHonoursRowStride) {
    const Ptm p = onePixel(kPixel);
    std::uint8_t buf[5] = {1, 2, 3, 4, 5};
    relight(CoeffView::of(p), {1, 0, 0}, {}, RgbBuffer<std::uint8_t>{buf, 5, true});
    EXPECT_EQ(std::vector<std::uint8_t>(buf, buf + 5), (std::vector<std::uint8_t>{239, 80, 159, 4, 5}));
}

TEST(Relight, MatchesTheReferenceLoop) {
    for (PtmFormat kind : {PtmFormat::Lrgb, PtmFormat::Rgb}) {
        const Ptm p = ptm::test::randomPtm(61, 17, kind, 7);
        for (Vec3 light : {Vec3{0, 0, 1}, Vec3{0.3f, -0.5f, 0.8f}, Vec3{-1, 0.2f, 0.1f}, Vec3{0.5f, 0.5f, -0.4f}}) {
            std::vector<std::uint8_t> ref(p.pixelCount() * 3);
            std::vector<float> reff(p.pixelCount() * 3);
            detail::relightReference(CoeffView::of(p), light, RgbBuffer<std::uint8_t>{ref.data(), 3 * 61});
            detail::relightReference(CoeffView::of(p), light, RgbBuffer<float>{reff.data(), 3 * 61});
            EXPECT_EQ(relight8(p, light).pixels, ref);
            EXPECT_EQ(relightFloat(p, light), reff);
        }
    }
}

TEST(Relight, StridedInterleavedViewEqualsPlanar) {
    // The OpenCV layout: 9 or 18 interleaved channels, colours in B,G,R order, padded rows, BGR out.
    // 1100 columns: 68 whole 16-pixel blocks and a 12-pixel tail on the packed path, several
    // scratch tiles (256 pixels) the last one partial otherwise; extra channels make the pixel
    // stride differ from the plane count (the generic gather).
    for (auto [kind, w, h, extra] : {std::tuple{PtmFormat::Lrgb, 37, 23, 0}, std::tuple{PtmFormat::Rgb, 37, 23, 0},
                                     std::tuple{PtmFormat::Lrgb, 1100, 3, 0}, std::tuple{PtmFormat::Rgb, 1100, 2, 0},
                                     std::tuple{PtmFormat::Lrgb, 600, 2, 3}, std::tuple{PtmFormat::Rgb, 29, 5, 1}}) {
        const Ptm p = ptm::test::randomPtm(w, h, kind, 11);
        const auto il = ptm::test::interleaveBgr(p, extra);
        for (RelightMode mode :
             {RelightMode::Default, RelightMode::DiffuseGain, RelightMode::Specular, RelightMode::Normals}) {
            RelightParams params;
            params.mode = mode;
            const Vec3 light{0.4f, 0.3f, 0.7f};
            const auto planar = relight8(p, light, params).pixels;
            std::vector<std::uint8_t> bgr(p.pixelCount() * 3 + 4, 0);
            relight(il.view(p), light, params, RgbBuffer<std::uint8_t>{bgr.data() + 4, 3 * w, true});
            for (std::size_t i = 0; i < p.pixelCount(); ++i)
                for (int c = 0; c < 3; ++c)
                    ASSERT_EQ(bgr[4 + 3 * i + c], planar[3 * i + 2 - c]) << "mode " << int(mode) << " pixel " << i;
            std::vector<float> fbgr(p.pixelCount() * 3);
            relight(il.view(p), light, params, RgbBuffer<float>{fbgr.data(), 3 * w, true});
            const auto fplanar = relightFloat(p, light, params);
            for (std::size_t i = 0; i < p.pixelCount(); ++i)
                for (int c = 0; c < 3; ++c) ASSERT_EQ(fbgr[3 * i + c], fplanar[3 * i + 2 - c]);
        }
    }
}

TEST(Relight, ResultsIndependentOfThreadCount) {
    // 300 x 200: rowGrain(300) = 55 rows, so 4 chunks shared out differently by 1, 2, 3 threads.
    for (PtmFormat kind : {PtmFormat::Lrgb, PtmFormat::Rgb}) {
        const Ptm p = ptm::test::randomPtm(300, 200, kind, 3);
        for (RelightMode mode : {RelightMode::Default, RelightMode::Specular}) {
            RelightParams params;
            params.mode = mode;
            const auto one = relight8(p, {0.2f, 0.1f, 0.9f}, params, Exec{1, {}}).pixels;
            for (int t : {2, 3, 16}) EXPECT_EQ(relight8(p, {0.2f, 0.1f, 0.9f}, params, Exec{t, {}}).pixels, one);
        }
    }
}

TEST(Relight, ReportsProgressAndCancels) {
    // One thread: progress comes from the calling thread after each of the 4 chunks, so the
    // calls are deterministic (with more threads a worker may take every chunk).
    const Ptm p = ptm::test::randomPtm(300, 200, PtmFormat::Lrgb, 5);
    double last = 0;
    int calls = 0;
    relight8(p, {0, 0, 1}, {}, Exec{1, [&](double f) {
                                        EXPECT_GE(f, last);
                                        last = f;
                                        ++calls;
                                        return true;
                                    }});
    EXPECT_EQ(last, 1.0);
    EXPECT_GE(calls, 4);
    int stopAfter = 2;
    EXPECT_THROW(relight8(p, {0, 0, 1}, {}, Exec{1, [&](double) { return --stopAfter > 0; }}), Cancelled);
    EXPECT_EQ(stopAfter, 0);
}

TEST(Relight, NanCoefficientsGiveBlack) {
    const float nan = std::numeric_limits<float>::quiet_NaN();
    const Ptm p = onePixel(std::array<float, 9>{0, 0, 0, 0, 0, nan, 1, 1, 1});
    EXPECT_EQ(relight8(p, {0, 0, 1}).pixels, (std::vector<std::uint8_t>{0, 0, 0}));
    EXPECT_EQ(relightFloat(p, {0, 0, 1}), (std::vector<float>{0, 0, 0}));
}

TEST(Relight, RejectsBadArguments) {
    const Ptm p = onePixel(kPixel);
    const CoeffView v = CoeffView::of(p);
    std::uint8_t buf[3];
    auto fieldOf = [](auto&& fn) -> std::string {
        try {
            fn();
        } catch (const Error& e) {
            return e.field();
        }
        return "<no error>";
    };
    EXPECT_EQ(fieldOf([&] { relight(v, {0, 0, 0}, {}, RgbBuffer<std::uint8_t>{buf, 3}); }), "light");
    EXPECT_EQ(fieldOf([&] { relight(v, {0, 0, 1}, {}, RgbBuffer<std::uint8_t>{nullptr, 3}); }), "out");
    EXPECT_EQ(fieldOf([&] { relight(v, {0, 0, 1}, {}, RgbBuffer<std::uint8_t>{buf, 2}); }), "out");
    CoeffView missing = v;
    missing.base[7] = nullptr;
    EXPECT_EQ(fieldOf([&] { relight(missing, {0, 0, 1}, {}, RgbBuffer<std::uint8_t>{buf, 3}); }), "coeffs");
    CoeffView empty = v;
    empty.width = 0;
    EXPECT_EQ(fieldOf([&] { relight(empty, {0, 0, 1}, {}, RgbBuffer<std::uint8_t>{buf, 3}); }), "coeffs");
    EXPECT_EQ(fieldOf([&] { relight8(Ptm{}, {0, 0, 1}); }), "coeffs");
    RelightParams bad;
    bad.gain = std::numeric_limits<float>::infinity();
    EXPECT_EQ(fieldOf([&] { relight8(p, {0, 0, 1}, bad); }), "gain");
    bad = {};
    bad.exponent = -1;
    EXPECT_EQ(fieldOf([&] { relight8(p, {0, 0, 1}, bad); }), "exponent");
    bad = {};
    bad.mode = RelightMode(42);
    EXPECT_EQ(fieldOf([&] { relight8(p, {0, 0, 1}, bad); }), "mode");
}

namespace {

// `p` packed like an OpenCV Mat, rows padded with poison floats. LRGB (CV_32FC(9)): a0..a5 in
// channels 0..5, colour c in channel 6 + colourOrder[c]; RGB (CV_32FC(18)): colour c's a0..a5 in
// channels 6 * colourOrder[c] ... + 5. Both are orders the fused kernel takes.
struct PackedView {
    std::vector<float> data;
    CoeffView view;
};
PackedView packGrouped(const Ptm& p, const std::array<int, 3>& colourOrder) {
    const int w = p.width(), h = p.height(), planes = p.planes();
    const std::ptrdiff_t rowStride = planes * std::ptrdiff_t(w) + 3;
    int order[18] = {0, 1, 2, 3, 4, 5};
    for (int c = 0; c < 3; ++c) {
        const int to = colourOrder[std::size_t(c)];
        if (p.kind() == PtmFormat::Lrgb)
            order[lrgbColourPlane(c)] = 6 + to;
        else
            for (int i = 0; i < 6; ++i) order[rgbCoeffPlane(c, i)] = 6 * to + i;
    }
    PackedView r;
    r.data.assign(std::size_t(rowStride * h), -99.0f);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            for (int q = 0; q < planes; ++q) r.data[std::size_t(y * rowStride + planes * x + order[q])] = p.at(q, x, y);
    r.view = CoeffView::interleaved(r.data.data(), w, h, p.kind(), planes, rowStride, order);
    return r;
}

// relight() of the view equals the reference loop, byte for byte and float for float, RGB and BGR.
void expectEqualsReference(const CoeffView& v, Vec3 light, const std::string& what) {
    const std::size_t n = std::size_t(v.width) * std::size_t(v.height) * 3;
    for (bool bgr : {false, true}) {
        std::vector<std::uint8_t> got8(n), want8(n);
        std::vector<float> gotF(n), wantF(n);
        relight(v, light, {}, RgbBuffer<std::uint8_t>{got8.data(), 3 * v.width, bgr});
        relight(v, light, {}, RgbBuffer<float>{gotF.data(), 3 * v.width, bgr});
        detail::relightReference(v, light, RgbBuffer<std::uint8_t>{want8.data(), 3 * v.width, bgr});
        detail::relightReference(v, light, RgbBuffer<float>{wantF.data(), 3 * v.width, bgr});
        for (std::size_t i = 0; i < n; ++i) {
            ASSERT_EQ(got8[i], want8[i]) << what << " bgr " << bgr << " element " << i;
            ASSERT_EQ(gotF[i], wantF[i]) << what << " bgr " << bgr << " element " << i;
        }
    }
}

}  // namespace

TEST(Relight, PackedViewEqualsTheReferenceLoopForEveryColourOrder) {
    // Grouped coefficients (LRGB: a0..a5 in channels 0..5; RGB: each colour's a0..a5 in one
    // group of six) take the fused kernel (16-pixel blocks, the interleave plan of the colour
    // order, bytes packed in registers); widths below, at and around one block, and with several
    // blocks (odd and even counts: bytes go out in pairs) and a tail; an odd height. (Finite
    // coefficients only: the reference loop lets NaN through where relight writes 0;
    // Deinterleave.* checks NaN against planar.)
    for (PtmFormat kind : {PtmFormat::Lrgb, PtmFormat::Rgb})
        for (int w : {1, 15, 16, 17, 47, 100}) {
            const Ptm p = ptm::test::randomPtm(w, 3, kind, unsigned(100 + w));
            std::array<int, 3> colourOrder{0, 1, 2};
            do {
                const PackedView packed = packGrouped(p, colourOrder);
                for (Vec3 light : {Vec3{0.3f, 0.4f, 0.866f}, Vec3{-0.7f, 0.1f, -0.2f}})
                    expectEqualsReference(packed.view, light,
                                          std::string(kind == PtmFormat::Lrgb ? "LRGB" : "RGB") + " width " +
                                              std::to_string(w) + " order " + std::to_string(colourOrder[0]) +
                                              std::to_string(colourOrder[1]) + std::to_string(colourOrder[2]));
            } while (std::next_permutation(colourOrder.begin(), colourOrder.end()));
        }
}

TEST(Relight, PackedViewRoundsEveryByteValueLikeTheReferenceLoop) {
    // L = 1 (light straight on, a5 = 1), so each output is its colour: every byte value 0..255 at
    // every output position of a block, from colours just below, at and just above the rounding
    // boundaries (k + 0.5) / 255, plus values that clamp.
    const int w = 16 * 17, h = 3;
    Ptm p(w, h, PtmFormat::Lrgb);
    for (std::size_t i = 0; i < p.pixelCount(); ++i) {
        p.plane(5)[i] = 1.0f;
        for (int c = 0; c < 3; ++c) {
            const std::size_t q = 3 * i + std::size_t(c);
            const float boundary = float((double(q % 256) + 0.5) / 255.0);
            const float below = std::nextafter(boundary, 0.0f), above = std::nextafter(boundary, 1.0f);
            float v = q % 3 == 0 ? below : q % 3 == 1 ? boundary : above;
            if (q % 97 == 0) v = q % 2 ? 1.5f : -0.25f;
            p.plane(lrgbColourPlane(c))[i] = v;
        }
    }
    const PackedView packed = packGrouped(p, {2, 1, 0});
    expectEqualsReference(packed.view, {0, 0, 1}, "byte values");
    std::vector<std::uint8_t> out(p.pixelCount() * 3);
    relight(packed.view, {0, 0, 1}, {}, RgbBuffer<std::uint8_t>{out.data(), 3 * w, true});
    std::array<bool, 256> seen{};
    for (std::uint8_t b : out) seen[b] = true;
    EXPECT_EQ(std::count(seen.begin(), seen.end(), true), 256);
}

TEST(Relight, ExtremeProductsSaturateLikeTheReferenceLoop) {
    // The 16-pixel kernel clamps two of the three colours only at 1 and lets the unsigned pack
    // clamp at 0 (a NaN or a product beyond the int32 range truncates to INT_MIN, which packs to
    // 0). With the light straight on each output is one coefficient (LRGB: its colour, L = a5 = 1;
    // RGB: a5): infinities, values whose product with 255 leaves the int32 range, -0, denormals and
    // values next to 0 and 1, at every output position of a block, in every colour order, planar
    // and packed, LRGB and RGB; NaN gives 0.
    const float inf = std::numeric_limits<float>::infinity(), big = std::numeric_limits<float>::max();
    const float denormal = std::numeric_limits<float>::denorm_min();
    const std::vector<float> values{inf,
                                    -inf,
                                    big,
                                    -big,
                                    1e30f,
                                    -1e30f,
                                    8.5e6f,
                                    -8.5e6f,
                                    65536.0f,
                                    257.0f,
                                    1.0f,
                                    std::nextafter(1.0f, 2.0f),
                                    std::nextafter(1.0f, 0.0f),
                                    0.5f,
                                    -0.5f,
                                    -1.0f,
                                    0.0f,
                                    -0.0f,
                                    denormal,
                                    -denormal,
                                    std::nextafter(0.0f, 1.0f) * 4096,
                                    1.0f / 510.0f,
                                    -1.0f / 510.0f};
    ASSERT_NE(values.size() % 2, 0u);  // coprime to 48: every value visits every position
    ASSERT_NE(values.size() % 3, 0u);
    const int w = 16 * 7 + 5, h = 2;
    for (PtmFormat kind : {PtmFormat::Lrgb, PtmFormat::Rgb}) {
        // The value of colour c: LRGB its colour times L = 1; RGB its polynomial, = a5.
        auto valuePlane = [&](int c) { return kind == PtmFormat::Lrgb ? lrgbColourPlane(c) : rgbCoeffPlane(c, 5); };
        Ptm p(w, h, kind);
        for (std::size_t i = 0; i < p.pixelCount(); ++i) {
            if (kind == PtmFormat::Lrgb) p.plane(5)[i] = 1.0f;
            for (int c = 0; c < 3; ++c) p.plane(valuePlane(c))[i] = values[(3 * i + std::size_t(c)) % values.size()];
        }
        expectEqualsReference(CoeffView::of(p), {0, 0, 1}, "planar extremes");
        std::array<int, 3> colourOrder{0, 1, 2};
        do {
            expectEqualsReference(packGrouped(p, colourOrder).view, {0, 0, 1}, "packed extremes");
        } while (std::next_permutation(colourOrder.begin(), colourOrder.end()));
        const float nan = std::numeric_limits<float>::quiet_NaN();
        for (int c = 0; c < 3; ++c) p.plane(valuePlane(c))[std::size_t(17 + c)] = nan;
        do {
            const PackedView packed = packGrouped(p, colourOrder);
            for (const CoeffView& v : {CoeffView::of(p), packed.view}) {
                std::vector<std::uint8_t> out(p.pixelCount() * 3);
                relight(v, {0, 0, 1}, {}, RgbBuffer<std::uint8_t>{out.data(), 3 * w});
                for (int c = 0; c < 3; ++c)
                    EXPECT_EQ(out[3 * std::size_t(17 + c) + std::size_t(c)], 0) << "NaN, colour " << c;
            }
        } while (std::next_permutation(colourOrder.begin(), colourOrder.end()));
    }
}

TEST(Relight, PlanarPtmEqualsTheReferenceLoopInBothColourOrders) {
    // A Ptm's own layout takes the same 16-pixel block kernel as the packed one, tails by the row loop.
    for (PtmFormat kind : {PtmFormat::Lrgb, PtmFormat::Rgb})
        for (int w : {1, 15, 16, 17, 47, 100}) {
            const Ptm p = ptm::test::randomPtm(w, 3, kind, unsigned(300 + w));
            for (Vec3 light : {Vec3{0.3f, 0.4f, 0.866f}, Vec3{-0.7f, 0.1f, -0.2f}})
                expectEqualsReference(CoeffView::of(p), light, "planar width " + std::to_string(w));
        }
}

TEST(Relight, StreamedFloatOutputEqualsTheReferenceLoop) {
    // Float output of a view beyond 16 MB (coefficients and output) into 64-byte aligned rows is
    // written with streaming stores, planar and packed alike; the values must not change.
    const int w = 1024, h = 400;
    const Ptm p = ptm::test::randomPtm(w, h, PtmFormat::Lrgb, 17);
    const PackedView packed = packGrouped(p, {2, 1, 0});
    const std::size_t n = std::size_t(w) * h * 3;
    std::vector<float> storage(n + 16);
    float* out = storage.data();
    while (reinterpret_cast<std::uintptr_t>(out) % 64 != 0) ++out;
    std::vector<float> want(n);
    for (const CoeffView& v : {CoeffView::of(p), packed.view})
        for (bool bgr : {false, true}) {
            const Vec3 light{0.2f, -0.3f, 0.9f};
            relight(v, light, {}, RgbBuffer<float>{out, 3 * w, bgr});
            detail::relightReference(v, light, RgbBuffer<float>{want.data(), 3 * w, bgr});
            for (std::size_t i = 0; i < n; ++i) ASSERT_EQ(out[i], want[i]) << "bgr " << bgr << " element " << i;
        }
}
