// SPDX-License-Identifier: Apache-2.0
// HSH fits with near lights: on the rendered dome capture (near_capture.hpp) the fit with each
// pixel's own light reaches what the same surface gives under distant lights; far lamps give the
// directional fit; streaming and thread independence; bad input.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "near_capture.hpp"
#include "ptm/error.hpp"
#include "ptm/hsh_fit.hpp"
#include "ptm/rti.hpp"

using namespace ptm;

namespace {

HshFitParams nearHsh(const ::ptm::test::NearCapture& c) {
    HshFitParams o;
    o.nearLights = c.lamps;
    return o;
}

std::vector<std::uint8_t> fitBytes(const ::ptm::test::NearCapture& c, const HshFitParams& o) {
    HshFitter f(c.width, c.height, c.centreDirections, o);
    f.addAll(c.views(), 0);
    return f.finishFile().bytes;
}

// Relit at `light` against the Lambertian truth (exposure · albedo · max(0, n·l)): the RMSE in
// 8-bit levels, and the mean relit/truth of the outer ring (beyond 0.4 widths from the centre)
// over that of the centre (within 0.1 widths).
struct Relit {
    double rmse, ringOverCentre;
};
Relit relitAgainstTruth(const Rti& rti, const ::ptm::test::NearCapture& c, Vec3 light, double exposure = 0.62) {
    const Vec3 l = normalized(light);
    const auto img = relightFloat(rti, l);
    double se = 0, ring = 0, centre = 0;
    int ringN = 0, centreN = 0;
    for (int y = 0; y < c.height; ++y)
        for (int x = 0; x < c.width; ++x) {
            const std::size_t q = std::size_t(y) * c.width + x;
            const auto& n = c.normals[q];
            const double shade = std::max(0.0, double(n.x) * l.x + double(n.y) * l.y + double(n.z) * l.z);
            const double r = std::hypot(x + 0.5 - 0.5 * c.width, y + 0.5 - 0.5 * c.height) / c.width;
            double got = 0, want = 0;
            for (int ch = 0; ch < 3; ++ch) {
                const double t = std::min(1.0, exposure * c.albedo[q * 3 + ch] * shade);
                const double g = double(img[q * 3 + ch]);
                se += (g - t) * (g - t) * 255 * 255;
                got += g, want += t;
            }
            if (want > 0 && r > 0.4) ring += got / want, ++ringN;
            if (want > 0 && r < 0.1) centre += got / want, ++centreN;
        }
    return {std::sqrt(se / (3.0 * c.normals.size())), (ring / ringN) / (centre / centreN)};
}

}  // namespace

// The rendered stand-in for the held-out dome capture (issue 26): 45 lamps at 1.5 image widths.
TEST(HshNearLights, DomeCaptureAsGoodAsDistantLights) {
    const int w = 160, h = 160;
    const auto dirs = ::ptm::test::spreadLights(45);
    const auto c = ::ptm::test::renderNearCapture(w, h, dirs, 1.5);
    const auto distant = ::ptm::test::renderNearCapture(w, h, dirs, 0);
    const Rti asDirectional = decodeRti(fitBytes(c, {}));
    const Rti nearFit = decodeRti(fitBytes(c, nearHsh(c)));
    const Rti distantFit = decodeRti(fitBytes(distant, {}));
    const Vec3 tests[] = {{0, 0, 1}, {0.5f, 0.2f, 0.84f}, {-0.4f, -0.45f, 0.8f}};
    for (const Vec3& l : tests) {
        const Relit d = relitAgainstTruth(asDirectional, c, l), nr = relitAgainstTruth(nearFit, c, l),
                    far = relitAgainstTruth(distantFit, distant, l);
        std::printf(
            "HSH relit (%.2f,%.2f,%.2f): RMSE directions from the centre %.2f, near lights %.2f, distant "
            "lights %.2f levels; ring/centre %.4f / %.4f / %.4f\n",
            double(l.x), double(l.y), double(l.z), d.rmse, nr.rmse, far.rmse, d.ringOverCentre, nr.ringOverCentre,
            far.ringOverCentre);
        EXPECT_LE(nr.rmse, far.rmse + 0.5);
        EXPECT_LT(nr.rmse, 0.6 * d.rmse);  // the spotlight was there and is gone
        EXPECT_NEAR(nr.ringOverCentre, far.ringOverCentre, 0.01);
    }
    EXPECT_LT(relitAgainstTruth(asDirectional, c, {0, 0, 1}).ringOverCentre, 0.95);
}

TEST(HshNearLights, DistantLampsGiveTheDirectionalFit) {
    const auto c = ::ptm::test::renderNearCapture(64, 48, ::ptm::test::spreadLights(24), 1.5);
    ::ptm::test::NearCapture far = c;
    for (auto& pos : far.lamps.positions) pos = {pos.x * 1e4f, pos.y * 1e4f, pos.z * 1e4f};
    for (int order : {2, 3}) {
        HshFitParams directional;
        directional.order = order;
        HshFitParams near = nearHsh(far);
        near.order = order;
        const Rti d = decodeRti(fitBytes(c, directional)), n = decodeRti(fitBytes(far, near));
        ASSERT_EQ(d.coeffs.size(), n.coeffs.size());
        // The same ridge and ranges up to rounding: coefficients within a byte step of each other.
        double worst = 0, step = 0;
        for (std::size_t q = 0; q < d.coeffs.size(); ++q)
            worst = std::max(worst, double(std::abs(d.coeffs[q] - n.coeffs[q])));
        for (float s : d.scale) step = std::max(step, double(s) / 255);
        EXPECT_LE(worst, 1.01 * step) << "order " << order;
        // Relit, the two files agree to a fraction of a level.
        const auto a = relightFloat(d, {0.3f, 0.2f, 0.93f}), b = relightFloat(n, {0.3f, 0.2f, 0.93f});
        double se = 0;
        for (std::size_t q = 0; q < a.size(); ++q) se += double(a[q] - b[q]) * (a[q] - b[q]);
        EXPECT_LT(std::sqrt(se / double(a.size())) * 255, 0.5) << "order " << order;
    }
}

TEST(HshNearLights, StreamingAndThreadsGiveTheSameBytes) {
    const auto c = ::ptm::test::renderNearCapture(90, 50, ::ptm::test::spreadLights(20), 1.2);
    HshFitParams one = nearHsh(c), two = one;
    one.exec.threads = 1, two.exec.threads = 2;
    const auto a = fitBytes(c, one);
    // Two threads, one photo at a time in bands of 16 rows.
    HshFitter f(c.width, c.height, c.centreDirections, two);
    const auto views = c.views();
    for (int y0 = 0; y0 < c.height; y0 += 16)
        for (int i = 0; i < int(views.size()); ++i)
            f.add(i, views[std::size_t(i)].rows(y0, std::min(16, c.height - y0)), y0);
    const auto b = f.finishFile().bytes;
    EXPECT_TRUE(a == b);
}

TEST(HshNearLights, BadInputIsAnError) {
    const auto c = ::ptm::test::renderNearCapture(32, 32, ::ptm::test::spreadLights(12), 1.5);
    auto expectError = [&](HshFitParams o, const std::string& part) {
        try {
            HshFitter f(32, 32, c.centreDirections, o);
            FAIL() << "accepted: " << part;
        } catch (const Error& e) {
            EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
        }
    };
    HshFitParams below = nearHsh(c);
    below.nearLights->positions[4].z = -0.1f;
    expectError(below, "light 4");
    HshFitParams fewer = nearHsh(c);
    fewer.nearLights->positions.pop_back();
    expectError(fewer, "11 lamp positions for 12");
    HshFitParams noWidth = nearHsh(c);
    noWidth.nearLights->imageWidth = 0;
    expectError(noWidth, "image width");
    HshFitParams trimmed = nearHsh(c);
    trimmed.trimDark = 1;
    expectError(trimmed, "trimmed");
}
