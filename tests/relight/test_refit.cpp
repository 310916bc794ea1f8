// SPDX-License-Identifier: Apache-2.0
// Refits (ptm/reflectance.hpp): a reflectance sampled under the refit lights and fitted as a PTM
// or an HSH RTI; exact where the target can hold the source, the same at every thread count.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "ptm/error.hpp"
#include "ptm/reflectance.hpp"
#include "ptm/rti.hpp"
#include "ptm_test/synthetic.hpp"

namespace ptm {
namespace {

float largestPlaneDifference(const Ptm& a, const Ptm& b) {
    float worst = 0;
    for (int p = 0; p < a.planes(); ++p)
        for (std::size_t i = 0; i < a.pixelCount(); ++i)
            worst = std::max(worst, std::abs(a.plane(p)[i] - b.plane(p)[i]));
    return worst;
}

TEST(Refit, LightsAreUnitDirectionsSpreadInsideTheDisk) {
    const std::vector<Vec3> lights = refitLights(200);
    ASSERT_EQ(lights.size(), 200u);
    int right = 0, up = 0;
    for (const Vec3& l : lights) {
        EXPECT_NEAR(l.x * l.x + l.y * l.y + l.z * l.z, 1.0f, 1e-5f);
        EXPECT_LE(std::hypot(l.x, l.y), 0.98f + 1e-6f);
        EXPECT_GT(l.z, 0.0f);
        right += l.x > 0, up += l.y > 0;
    }
    // Evenly spread: each half of the disk holds about half the lights.
    EXPECT_NEAR(right, 100, 10);
    EXPECT_NEAR(up, 100, 10);
    EXPECT_THROW(refitLights(0), Error);
}

TEST(Refit, APtmRefitsToItsOwnKindExactly) {
    for (Kind kind : {Kind::Lrgb, Kind::Rgb}) {
        const Ptm source = ptm_test::smoothPtm(13, 9, kind, 4);
        const Ptm fit = fitPtmTo(Reflectance(source), kind, 64);
        ASSERT_EQ(fit.kind(), kind);
        ASSERT_EQ(fit.width(), 13);
        ASSERT_EQ(fit.height(), 9);
        // The same function; RGB also the same planes (LRGB's split of colour and luminance
        // is the fitter's own: its colour's largest component is 1).
        EXPECT_LT(refitRmsError(Reflectance(source), Reflectance(fit), 64), 0.05);
        if (kind == Kind::Rgb) {
            EXPECT_LT(largestPlaneDifference(source, fit), 2e-3f);
        }
    }
}

TEST(Refit, LrgbToRgbByFitMatchesTheExactConversion) {
    const Ptm lrgb = ptm_test::smoothPtm(11, 7, Kind::Lrgb, 2);
    const Ptm fit = fitPtmTo(Reflectance(lrgb), Kind::Rgb, 100);
    EXPECT_LT(largestPlaneDifference(lrgbToRgb(lrgb), fit), 2e-3f);
}

TEST(Refit, ErrorMeasuresWhatTheFitLoses) {
    const Ptm a = ptm_test::smoothPtm(9, 6, Kind::Rgb, 1);
    EXPECT_EQ(refitRmsError(Reflectance(a), Reflectance(a), 50), 0.0);
    Ptm b = a;
    for (std::size_t i = 0; i < b.pixelCount(); ++i) b.plane(rgbCoeffPlane(1, 5))[i] += 2.0f / 255.0f;  // G + 2 levels
    // Only G (a third of the values) moves, by 2 levels everywhere: RMS 2 / sqrt(3).
    EXPECT_NEAR(refitRmsError(Reflectance(a), Reflectance(b), 50), 2.0 / std::sqrt(3.0), 1e-3);
    EXPECT_THROW(refitRmsError(Reflectance(a), Reflectance(ptm_test::smoothPtm(9, 5, Kind::Rgb, 1)), 50), Error);
}

TEST(Refit, HshOfAPtmReadsBackAsAnRtiThatFollowsIt) {
    const Ptm source = ptm_test::smoothPtm(12, 8, Kind::Rgb, 3);
    double rms[2];
    for (int order : {2, 3}) {
        const Rti rti = decodeRti(fitHshTo(Reflectance(source), order, 100), "refit.rti");
        EXPECT_EQ(rti.width, 12);
        EXPECT_EQ(rti.height, 8);
        EXPECT_EQ(rti.terms, order * order);
        rms[order - 2] = refitRmsError(Reflectance(source), Reflectance(rti, "refit.rti"), 100);
    }
    // HSH follows a biquadratic closely but not exactly, the third order closer than the second.
    EXPECT_GT(rms[1], 0.0);
    EXPECT_LT(rms[1], rms[0]);
    EXPECT_LT(rms[1], 8.0);
    std::printf("HSH refit of a smooth PTM: RMS %.2f (order 2), %.2f (order 3) levels\n", rms[0], rms[1]);
}

TEST(Refit, ResultsDoNotDependOnTheThreadCount) {
    const Ptm source = ptm_test::randomPtm(37, 29, Kind::Rgb, 8);
    const Ptm one = fitPtmTo(Reflectance(source), Kind::Lrgb, 80, Exec{1, {}});
    const Ptm three = fitPtmTo(Reflectance(source), Kind::Lrgb, 80, Exec{3, {}});
    EXPECT_EQ(largestPlaneDifference(one, three), 0.0f);
    EXPECT_EQ(fitHshTo(Reflectance(source), 2, 60, Exec{1, {}}), fitHshTo(Reflectance(source), 2, 60, Exec{3, {}}));
    EXPECT_EQ(refitRmsError(Reflectance(source), Reflectance(one), 60, Exec{1, {}}),
              refitRmsError(Reflectance(source), Reflectance(one), 60, Exec{3, {}}));
}

TEST(Refit, ProgressReachesTheEndAndCanCancel) {
    const Ptm source = ptm_test::smoothPtm(8, 300, Kind::Lrgb, 5);
    double last = 0;
    fitPtmTo(Reflectance(source), Kind::Lrgb, 40, Exec{1, [&](double f) {
                                                           EXPECT_GE(f, last);
                                                           last = f;
                                                           return true;
                                                       }});
    EXPECT_EQ(last, 1.0);
    EXPECT_THROW(fitPtmTo(Reflectance(source), Kind::Lrgb, 40, Exec{1, [](double) { return false; }}), Cancelled);
}

}  // namespace
}  // namespace ptm
