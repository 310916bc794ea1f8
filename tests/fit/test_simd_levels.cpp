// SPDX-License-Identifier: Apache-2.0
// The fit at every SIMD level this CPU runs (simd::ForceLevel), in one process: the dispatched
// accumulation is built without FMA contraction, so every level gives the same PTM, bit for bit,
// for each sample type.

#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

#include "fit_helpers.hpp"
#include "ptm/fit.hpp"
#include "simd/simd.hpp"

using namespace ptm;

namespace {

std::vector<float> fitAt(simd::Level level, const std::vector<ImageView>& views, const std::vector<Vec3>& lights,
                         PtmFormat kind, int trim = 0, int threads = 0) {
    simd::ForceLevel force(level);
    FitParams opt;
    opt.kind = kind;
    opt.trimDark = opt.trimBright = trim;
    if (threads > 0) opt.exec.threads = threads;
    const Ptm p = fitPtm(views, lights, opt);
    std::vector<float> all;
    for (int q = 0; q < p.planes(); ++q) all.insert(all.end(), p.plane(q), p.plane(q) + p.pixelCount());
    return all;
}

template <class T>
std::vector<std::vector<T>> convert(const ::ptm::test::Capture& c, float scale) {
    std::vector<std::vector<T>> out;
    for (const auto& im : c.images) {
        std::vector<T> v(im.size());
        for (std::size_t i = 0; i < im.size(); ++i) v[i] = T(std::clamp(im[i], 0.0f, 1.0f) * scale);
        out.push_back(std::move(v));
    }
    return out;
}

}  // namespace

TEST(SimdLevels, FitIsIdenticalAtEveryLevel) {
    // 83 pixels wide: full 64-pixel blocks and a tail shorter than 16 values.
    const ::ptm::test::Capture c = ::ptm::test::lambertCapture(83, 5, 17, 0.01, 4);
    const auto u8 = convert<std::uint8_t>(c, 255.0f);
    const auto u16 = convert<std::uint16_t>(c, 65535.0f);
    std::vector<ImageView> f32v = c.views(), u8v, u16v;
    for (const auto& im : u8) u8v.push_back(ImageView::packed(im.data(), c.width, c.height, 3, SampleType::U8));
    for (const auto& im : u16) u16v.push_back(ImageView::packed(im.data(), c.width, c.height, 3, SampleType::U16));
    for (PtmFormat kind : {PtmFormat::Lrgb, PtmFormat::Rgb})
        for (const auto* views : {&u8v, &u16v, &f32v}) {
            const std::vector<float> scalar = fitAt(simd::Level::Scalar, *views, c.lights, kind);
            for (int l = 1; l < simd::kLevels; ++l) {
                if (!simd::supported(simd::Level(l))) continue;
                EXPECT_EQ(fitAt(simd::Level(l), *views, c.lights, kind), scalar)
                    << simd::name(simd::Level(l)) << " kind " << int(kind) << " type " << int((*views)[0].type);
            }
        }
}

TEST(SimdLevels, TrimmedFitIsIdenticalAtEveryLevelAndThreadCount) {
    // 17 lights: the photos kept differ from pixel to pixel (noise), including ties of 8-bit samples.
    const ::ptm::test::Capture c = ::ptm::test::lambertCapture(83, 5, 17, 0.02, 4);
    const auto u8 = convert<std::uint8_t>(c, 255.0f);
    std::vector<ImageView> u8v, f32v = c.views();
    for (const auto& im : u8) u8v.push_back(ImageView::packed(im.data(), c.width, c.height, 3, SampleType::U8));
    for (PtmFormat kind : {PtmFormat::Lrgb, PtmFormat::Rgb})
        for (const auto* views : {&u8v, &f32v}) {
            const std::vector<float> scalar = fitAt(simd::Level::Scalar, *views, c.lights, kind, 2);
            EXPECT_EQ(fitAt(simd::best(), *views, c.lights, kind, 2, 1),
                      fitAt(simd::best(), *views, c.lights, kind, 2, 3));
            for (int l = 1; l < simd::kLevels; ++l) {
                if (!simd::supported(simd::Level(l))) continue;
                EXPECT_EQ(fitAt(simd::Level(l), *views, c.lights, kind, 2), scalar)
                    << simd::name(simd::Level(l)) << " kind " << int(kind) << " type " << int((*views)[0].type);
            }
        }
}
