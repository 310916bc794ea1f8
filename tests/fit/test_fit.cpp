// SPDX-License-Identifier: Apache-2.0
// Fitting: exactness on PTM-generated data, LRGB optimality against alternating least squares,
// streaming == in-memory, thread independence, trimming, sample types, errors before work.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numeric>
#include <random>

#include "fit/fit_detail.hpp"
#include "fit_helpers.hpp"
#include "ptm/error.hpp"
#include "ptm/fit.hpp"
#include "ptm/format.hpp"

using namespace ptm;
using ::ptm::test::biquad;

namespace {

// Images rendered exactly from an RGB PTM with random coefficients.
::ptm::test::Capture fromRgbPtm(const Ptm& p, int n) {
    ::ptm::test::Capture c;
    c.width = p.width(), c.height = p.height();
    c.lights = ::ptm::test::spreadLights(n);
    for (const auto& l : c.lights) {
        std::vector<float> im(p.pixelCount() * 3);
        for (std::size_t q = 0; q < p.pixelCount(); ++q)
            for (int ch = 0; ch < 3; ++ch) {
                float a[6];
                for (int k = 0; k < 6; ++k) a[k] = p.plane(rgbCoeffPlane(ch, k))[q];
                im[q * 3 + ch] = float(biquad(a, l));
            }
        c.images.push_back(std::move(im));
    }
    return c;
}

Ptm randomRgbPtm(int w, int h, unsigned seed) {
    Ptm p(w, h, PtmFormat::Rgb);
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(-0.5f, 0.5f);
    for (auto& v : p.data()) v = u(rng);
    for (int c = 0; c < 3; ++c)
        for (std::size_t q = 0; q < p.pixelCount(); ++q) p.plane(rgbCoeffPlane(c, 5))[q] += 0.7f;
    return p;
}

// Sum of squared errors of an LRGB PTM relit at the capture's lights.
double lrgbSse(const Ptm& p, const ::ptm::test::Capture& c) {
    double sse = 0;
    for (std::size_t i = 0; i < c.lights.size(); ++i)
        for (std::size_t q = 0; q < p.pixelCount(); ++q) {
            float a[6];
            for (int k = 0; k < 6; ++k) a[k] = p.plane(k)[q];
            const double L = biquad(a, c.lights[i]);
            for (int ch = 0; ch < 3; ++ch) {
                const double e = c.images[i][q * 3 + ch] - p.plane(6 + ch)[q] * L;
                sse += e * e;
            }
        }
    return sse;
}

// Sum of squared errors of an RGB PTM relit at light l against one photo.
double rgbSse(const Ptm& p, const std::vector<float>& image, const Vec3& l) {
    double sse = 0;
    for (std::size_t q = 0; q < p.pixelCount(); ++q)
        for (int c = 0; c < 3; ++c) {
            float a[6];
            for (int k = 0; k < 6; ++k) a[k] = p.plane(rgbCoeffPlane(c, k))[q];
            const double e = image[q * 3 + c] - biquad(a, l);
            sse += e * e;
        }
    return sse;
}

// Reference: the bilinear LRGB optimum of one pixel by alternating least squares.
double alsPixelSse(const ::ptm::test::Capture& c, std::size_t q, const detail::Design& d) {
    const int n = int(c.lights.size());
    double col[3] = {0, 0, 0};
    for (int i = 0; i < n; ++i)
        for (int ch = 0; ch < 3; ++ch) col[ch] += c.images[std::size_t(i)][q * 3 + ch] / n;
    std::vector<double> L(static_cast<std::size_t>(n));
    for (int it = 0; it < 300; ++it) {
        const double cc = col[0] * col[0] + col[1] * col[1] + col[2] * col[2];
        if (cc == 0) break;
        double a[6] = {};
        for (int i = 0; i < n; ++i) {
            double y = 0;
            for (int ch = 0; ch < 3; ++ch) y += c.images[std::size_t(i)][q * 3 + ch] * col[ch] / cc;
            for (int k = 0; k < 6; ++k) a[k] += d.pinv[std::size_t(k) * n + i] * y;
        }
        double ll = 0;
        for (int i = 0; i < n; ++i) {
            L[std::size_t(i)] = 0;
            for (int k = 0; k < 6; ++k) L[std::size_t(i)] += d.rows[std::size_t(i)][k] * a[k];
            ll += L[std::size_t(i)] * L[std::size_t(i)];
        }
        for (int ch = 0; ch < 3; ++ch) {
            double s = 0;
            for (int i = 0; i < n; ++i) s += c.images[std::size_t(i)][q * 3 + ch] * L[std::size_t(i)];
            col[ch] = ll > 0 ? s / ll : 0;
        }
    }
    double sse = 0;
    for (int i = 0; i < n; ++i)
        for (int ch = 0; ch < 3; ++ch) {
            const double e = c.images[std::size_t(i)][q * 3 + ch] - col[ch] * L[std::size_t(i)];
            sse += e * e;
        }
    return sse;
}

FitParams opts(PtmFormat k, int threads = 2) {
    FitParams o;
    o.kind = k;
    o.exec.threads = threads;
    return o;
}

}  // namespace

TEST(Fit, RgbRecoversThePtmThatMadeTheImages) {
    const Ptm truth = randomRgbPtm(37, 11, 1);
    const auto cap = fromRgbPtm(truth, 9);
    const Ptm fit = fitPtm(cap.views(), cap.lights, opts(PtmFormat::Rgb));
    ASSERT_EQ(fit.kind(), PtmFormat::Rgb);
    double maxErr = 0;
    for (std::size_t i = 0; i < truth.data().size(); ++i)
        maxErr = std::max(maxErr, double(std::fabs(truth.data()[i] - fit.data()[i])));
    EXPECT_LT(maxErr, 2e-4);
    EXPECT_EQ(fit.attributes.at("ptm:colorspace"), "sRGB");
}

TEST(Fit, LrgbReproducesAnLrgbModelExactlyAndItsColour) {
    // Photos = colour · biquadratic: the LRGB fit must reproduce them and C ∝ the mean colour.
    const int w = 16, h = 8;
    ::ptm::test::Capture cap;
    cap.width = w, cap.height = h;
    cap.lights = ::ptm::test::spreadLights(12);
    std::mt19937 rng(3);
    std::uniform_real_distribution<float> u(-0.3f, 0.3f), cu(0.1f, 0.9f);
    std::vector<std::array<float, 9>> truth(std::size_t(w) * h);
    for (auto& t : truth) {
        for (int k = 0; k < 5; ++k) t[std::size_t(k)] = u(rng);
        t[5] = 1.0f;
        for (int c = 0; c < 3; ++c) t[std::size_t(6 + c)] = cu(rng);
    }
    for (const auto& l : cap.lights) {
        std::vector<float> im(truth.size() * 3);
        for (std::size_t q = 0; q < truth.size(); ++q)
            for (int c = 0; c < 3; ++c)
                im[q * 3 + c] = truth[q][std::size_t(6 + c)] * float(biquad(truth[q].data(), l));
        cap.images.push_back(std::move(im));
    }
    const Ptm fit = fitPtm(cap.views(), cap.lights, opts(PtmFormat::Lrgb));
    EXPECT_LT(std::sqrt(lrgbSse(fit, cap) / (12.0 * w * h * 3)), 1e-5);
    // The split: C is the mean colour scaled so its largest component is 1.
    for (std::size_t q = 0; q < truth.size(); ++q) {
        double mean[3] = {};
        for (const auto& im : cap.images)
            for (int c = 0; c < 3; ++c) mean[c] += im[q * 3 + c] / 12.0;
        const double top = std::max({mean[0], mean[1], mean[2]});
        for (int c = 0; c < 3; ++c) EXPECT_NEAR(fit.plane(6 + c)[q], mean[c] / top, 1e-4);
    }
}

TEST(Fit, LrgbIsTheBilinearOptimum) {
    // Noisy non-PTM data: the closed-form LRGB must match alternating least squares.
    const auto cap = ::ptm::test::lambertCapture(24, 12, 15, 0.02, 5);
    const Ptm fit = fitPtm(cap.views(), cap.lights, opts(PtmFormat::Lrgb));
    const auto design = detail::makeDesign(checkLights(cap.lights));
    double als = 0;
    for (std::size_t q = 0; q < fit.pixelCount(); ++q) als += alsPixelSse(cap, q, design);
    const double ours = lrgbSse(fit, cap);
    EXPECT_LE(ours, als * 1.001) << "closed form " << ours << " vs ALS " << als;
    EXPECT_GE(ours, als * 0.999);
    // ... and is never worse than a per-channel RGB fit by more than the rank-1 constraint allows.
    const Ptm rgb = fitPtm(cap.views(), cap.lights, opts(PtmFormat::Rgb));
    const FitReport rr = evaluateFit(rgb, cap.views(), cap.lights, opts(PtmFormat::Rgb));
    EXPECT_GE(ours / (15.0 * fit.pixelCount() * 3), rr.rmse * rr.rmse * 0.999);
}

TEST(Fit, StreamingMatchesInMemoryAndThreadsDoNotMatter) {
    const auto cap = ::ptm::test::lambertCapture(70, 300, 8, 0.01, 7);  // > 1 band of 16384 pixels
    const auto views = cap.views();
    for (PtmFormat k : {PtmFormat::Lrgb, PtmFormat::Rgb}) {
        const Ptm a = fitPtm(views, cap.lights, opts(k, 1));
        for (const int threads : {2, 16}) {
            const Ptm b = fitPtm(views, cap.lights, opts(k, threads));
            EXPECT_EQ(a.data(), b.data()) << "thread count changed the result: " << threads;
            EXPECT_EQ(encodePtm(a), encodePtm(b)) << threads << " threads";
        }
        Fitter f(70, 300, cap.lights, opts(k));
        // Images in reverse order, in uneven bands that straddle the fitter's own bands.
        for (int i = 7; i >= 0; --i)
            for (int y = 0; y < 300;) {
                const int rows = std::min(300 - y, 37 + i);
                f.add(i, views[std::size_t(i)].rows(y, rows), y);
                y += rows;
            }
        const Ptm s = f.finish();
        double maxErr = 0;
        for (std::size_t q = 0; q < a.data().size(); ++q)
            maxErr = std::max(maxErr, double(std::fabs(a.data()[q] - s.data()[q])));
        EXPECT_LT(maxErr, 1e-4);
    }
}

// Every sample path of the all-images kernel (8-bit RGB / gray read in place, 16-bit, and the
// converted-scratch path taken for mixed channel orders) against the plain double-precision
// product pinv·samples, at a width with full blocks and a ragged tail; and 1 vs 3 threads.
TEST(Fit, KernelPathsMatchTheDoubleProductAndThreadsDoNotMatter) {
    const int w = 150, h = 5, n = 11;  // 150 = 2 blocks of 64 pixels + 22
    const auto cap = ::ptm::test::lambertCapture(w, h, n, 0.02, 3);
    const auto design = detail::makeDesign(checkLights(cap.lights));
    struct Case {
        const char* name;
        int channels;
        SampleType type;
        bool mixedOrder;
    };
    for (const Case& c :
         {Case{"u8 rgb", 3, SampleType::U8, false}, Case{"u8 gray", 1, SampleType::U8, false},
          Case{"u16 rgb", 3, SampleType::U16, false}, Case{"u8 mixed order", 3, SampleType::U8, true}}) {
        const double scale = c.type == SampleType::U8 ? 255.0 : 65535.0;
        std::vector<std::vector<std::uint16_t>> values;  // quantised samples, RGB order
        std::vector<std::vector<std::uint8_t>> bytes;
        std::vector<ImageView> views;
        for (int i = 0; i < n; ++i) {
            std::vector<std::uint16_t> q(std::size_t(w) * h * c.channels);
            for (std::size_t p = 0; p < std::size_t(w) * h; ++p)
                for (int ch = 0; ch < c.channels; ++ch)
                    q[p * c.channels + ch] = std::uint16_t(
                        std::lround(std::clamp(cap.images[std::size_t(i)][p * 3 + ch], 0.0f, 1.0f) * scale));
            const bool bgr = c.mixedOrder && i % 2;
            std::vector<std::uint8_t> b(q.size() * (c.type == SampleType::U8 ? 1 : 2));
            for (std::size_t p = 0; p < std::size_t(w) * h; ++p)
                for (int ch = 0; ch < c.channels; ++ch) {
                    const std::size_t dst = p * c.channels + (bgr ? 2 - ch : ch);
                    if (c.type == SampleType::U8)
                        b[dst] = std::uint8_t(q[p * c.channels + ch]);
                    else
                        std::memcpy(b.data() + 2 * dst, &q[p * c.channels + ch], 2);
                }
            values.push_back(std::move(q));
            bytes.push_back(std::move(b));
            views.push_back(ImageView::packed(bytes.back().data(), w, h, c.channels, c.type,
                                              bgr ? ChannelOrder::Bgr : ChannelOrder::Rgb));
        }
        const Ptm one = fitPtm(views, cap.lights, opts(PtmFormat::Rgb, 1));
        const Ptm three = fitPtm(views, cap.lights, opts(PtmFormat::Rgb, 3));
        EXPECT_EQ(one.data(), three.data()) << c.name << ": thread count changed the result";
        double maxErr = 0;
        for (std::size_t p = 0; p < std::size_t(w) * h; ++p)
            for (int ch = 0; ch < 3; ++ch)
                for (int k = 0; k < 6; ++k) {
                    double s = 0;
                    const int src = c.channels == 1 ? 0 : ch;
                    for (int i = 0; i < n; ++i)
                        s += design.pinv[std::size_t(k) * n + i] * values[std::size_t(i)][p * c.channels + src] / scale;
                    maxErr = std::max(maxErr, std::fabs(s - one.plane(rgbCoeffPlane(ch, k))[p]));
                }
        EXPECT_LT(maxErr, 2e-5) << c.name;
    }
}

TEST(Fit, BlackPixelsGiveFiniteCoefficients) {
    ::ptm::test::Capture cap = ::ptm::test::lambertCapture(8, 4, 12, 0.0, 1);
    for (auto& im : cap.images) std::fill(im.begin(), im.begin() + 8 * 3, 0.0f);  // the first row is black
    for (PtmFormat k : {PtmFormat::Lrgb, PtmFormat::Rgb}) {
        const Ptm fit = fitPtm(cap.views(), cap.lights, opts(k));
        for (float v : fit.data()) ASSERT_TRUE(std::isfinite(v));
        for (int x = 0; x < 8; ++x)
            for (int p = 0; p < fit.planes(); ++p)
                EXPECT_EQ(fit.at(p, x, 0), k == PtmFormat::Lrgb && p == 5 ? 1.0f : 0.0f) << "plane " << p;
    }
}

TEST(Fit, SampleTypesStrideAndChannelOrder) {
    const auto cap = ::ptm::test::lambertCapture(20, 10, 10, 0.0, 2);
    const Ptm ref = fitPtm(cap.views(), cap.lights, opts(PtmFormat::Rgb));
    std::vector<std::vector<std::uint16_t>> u16;
    std::vector<std::vector<std::uint8_t>> bgr8;
    std::vector<ImageView> v16, v8;
    const int stride = 20 * 3 + 5;  // padded rows
    for (const auto& im : cap.images) {
        std::vector<std::uint16_t> a(im.size());
        for (std::size_t i = 0; i < im.size(); ++i)
            a[i] = std::uint16_t(std::lround(std::clamp(im[i], 0.0f, 1.0f) * 65535));
        u16.push_back(std::move(a));
        std::vector<std::uint8_t> b(std::size_t(stride) * 10);
        for (int y = 0; y < 10; ++y)
            for (int x = 0; x < 20; ++x)
                for (int c = 0; c < 3; ++c)
                    b[std::size_t(y) * stride + x * 3 + (2 - c)] =
                        std::uint8_t(std::lround(std::clamp(im[(std::size_t(y) * 20 + x) * 3 + c], 0.0f, 1.0f) * 255));
        bgr8.push_back(std::move(b));
    }
    for (std::size_t i = 0; i < cap.images.size(); ++i) {
        v16.push_back(ImageView::packed(u16[i].data(), 20, 10, 3, SampleType::U16));
        ImageView v = ImageView::packed(bgr8[i].data(), 20, 10, 3, SampleType::U8, ChannelOrder::Bgr);
        v.rowStride = stride;
        v8.push_back(v);
    }
    const Ptm f16 = fitPtm(v16, cap.lights, opts(PtmFormat::Rgb));
    const Ptm f8 = fitPtm(v8, cap.lights, opts(PtmFormat::Rgb));
    double e16 = 0, e8 = 0;
    for (std::size_t q = 0; q < ref.data().size(); ++q) {
        e16 = std::max(e16, double(std::fabs(f16.data()[q] - ref.data()[q])));
        e8 = std::max(e8, double(std::fabs(f8.data()[q] - ref.data()[q])));
    }
    EXPECT_LT(e16, 2e-4);  // 16-bit keeps its precision...
    EXPECT_LT(e8, 0.05);   // ...8-bit is only as good as 1/255 noise through the pseudo-inverse
    EXPECT_LT(e16 * 20, e8);
}

TEST(Fit, LinearizeDecodesSrgbAndIsRecorded) {
    const auto cap = ::ptm::test::lambertCapture(6, 3, 8, 0.0, 4);
    ::ptm::test::Capture lin = cap;
    for (auto& im : lin.images)
        for (auto& v : im) v = detail::srgbToLinear(std::clamp(v, 0.0f, 1.0f));
    auto o = opts(PtmFormat::Rgb);
    o.linearize = true;
    const Ptm a = fitPtm(cap.views(), cap.lights, o);
    const Ptm b = fitPtm(lin.views(), lin.lights, opts(PtmFormat::Rgb));
    for (std::size_t q = 0; q < a.data().size(); ++q) ASSERT_NEAR(a.data()[q], b.data()[q], 1e-5);
    EXPECT_EQ(a.attributes.at("ptm:colorspace"), "linear");
    // 8-bit through the LUT gives the same as the formula on the 8-bit values.
    const detail::SampleConverter conv(SampleType::U8, true);
    const std::uint8_t px[3] = {0, 128, 255};
    float r = -1, g = -1, bl = -1;
    float* dst[3] = {&r, &g, &bl};
    conv.load(ImageView::packed(px, 1, 1, 3, SampleType::U8), 0, 0, 1, dst, true);
    EXPECT_EQ(r, 0.0f);
    EXPECT_NEAR(g, detail::srgbToLinear(128 / 255.0f), 1e-7);
    EXPECT_NEAR(bl, 1.0f, 1e-6);
}

TEST(Fit, TrimmingRemovesHighlightsAndShadows) {
    // A PTM-exact capture where each pixel gets one specular spike and one shadowed sample.
    const Ptm truth = randomRgbPtm(12, 6, 9);
    auto cap = fromRgbPtm(truth, 14);
    for (std::size_t q = 0; q < truth.pixelCount(); ++q) {
        const std::size_t hi = q % 14, lo = (q * 5 + 3) % 14;
        for (int c = 0; c < 3; ++c) {
            cap.images[hi][q * 3 + c] += 3.0f;
            if (lo != hi) cap.images[lo][q * 3 + c] -= 3.0f;
        }
    }
    auto o = opts(PtmFormat::Rgb);
    const Ptm plain = fitPtm(cap.views(), cap.lights, o);
    o.trimDark = 1, o.trimBright = 1;
    const Ptm trimmed = fitPtm(cap.views(), cap.lights, o);
    double ePlain = 0, eTrim = 0;
    for (std::size_t q = 0; q < truth.data().size(); ++q) {
        ePlain = std::max(ePlain, double(std::fabs(plain.data()[q] - truth.data()[q])));
        eTrim = std::max(eTrim, double(std::fabs(trimmed.data()[q] - truth.data()[q])));
    }
    EXPECT_GT(ePlain, 0.5);
    EXPECT_LT(eTrim, 1e-3);
    EXPECT_EQ(trimmed.attributes.at("ptm:trim_fallback_pixels"), "0");
    // Trimming needs all samples of a pixel at once.
    Fitter f(12, 6, cap.lights, o);
    EXPECT_THROW(f.add(0, cap.views()[0]), Error);
    // Trimmed LRGB runs the same solve with per-pixel weights.
    o.kind = PtmFormat::Lrgb;
    const Ptm tl = fitPtm(cap.views(), cap.lights, o);
    for (float v : tl.data()) ASSERT_TRUE(std::isfinite(v));
}

TEST(Fit, GainsUndoPerImageIntensity) {
    auto cap = ::ptm::test::lambertCapture(10, 10, 9, 0.0, 6);
    // A flat white card in the corner: it reads 0.8·lz.
    const Rect patch{0, 0, 4, 4};
    for (std::size_t i = 0; i < cap.images.size(); ++i)
        for (int y = 0; y < 4; ++y)
            for (int x = 0; x < 4; ++x)
                for (int c = 0; c < 3; ++c) cap.images[i][(std::size_t(y) * 10 + x) * 3 + c] = 0.8f * cap.lights[i].z;
    const Ptm ref = fitPtm(cap.views(), cap.lights, opts(PtmFormat::Lrgb));
    std::vector<double> means;
    for (std::size_t i = 0; i < cap.images.size(); ++i) {
        for (auto& v : cap.images[i]) v *= float(0.5 + 0.1 * double(i));  // the lamp flickers
        means.push_back(regionMean(cap.views()[i], patch));
    }
    const auto gains = gainsFromMeans(means, cap.lights);
    auto o = opts(PtmFormat::Lrgb);
    o.gains = gains;
    const Ptm g = fitPtm(cap.views(), cap.lights, o);
    // Same up to the common level (mean flicker 0.9): the polynomial scales (it carries the
    // brightness), the colour does not.
    const float level = 0.9f;
    for (std::size_t q = 0; q < ref.pixelCount(); ++q) {
        for (int k = 0; k < 6; ++k) ASSERT_NEAR(g.plane(k)[q], ref.plane(k)[q] * level, 1e-4);
        for (int c = 6; c < 9; ++c) ASSERT_NEAR(g.plane(c)[q], ref.plane(c)[q], 1e-4);
    }
    EXPECT_THROW(regionMean(cap.views()[0], Rect{8, 8, 4, 4}), Error);
}

TEST(Fit, BadInputIsRejectedBeforeWork) {
    const auto good = ::ptm::test::spreadLights(8);
    auto expectError = [](auto&& fn, const char* needle) {
        try {
            fn();
            ADD_FAILURE() << "no error, expected: " << needle;
        } catch (const Error& e) {
            EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
        }
    };
    expectError([&] { checkLights(std::vector<Vec3>(good.begin(), good.begin() + 5)); }, "at least 6");
    std::vector<Vec3> line;
    for (int i = 0; i < 8; ++i) line.push_back({-0.7f + 0.2f * i, 0.1f * (-0.7f + 0.2f * i), 1.0f});
    expectError([&] { checkLights(line); }, "one line");
    std::vector<Vec3> ring;
    for (int i = 0; i < 8; ++i) ring.push_back({0.5f * std::cos(i * 0.785f), 0.5f * std::sin(i * 0.785f), 0.866f});
    expectError([&] { checkLights(ring); }, "same elevation");
    auto dup = good;
    dup[5] = dup[2];
    expectError([&] { checkLights(dup); }, "duplicate");
    auto below = good;
    below[3].z = -0.1f;
    expectError([&] { checkLights(below); }, "z <= 0");
    auto zero = good;
    zero[1] = {0, 0, 0};
    expectError([&] { checkLights(zero); }, "zero");
    // Images: count, size, channels, rows.
    const auto cap = ::ptm::test::lambertCapture(6, 4, 8, 0.0, 1);
    auto views = cap.views();
    expectError([&] { fitPtm(std::span(views).first(7), cap.lights); }, "7 images for 8 lights");
    auto bad = views;
    bad[4].height = 3;
    expectError([&] { fitPtm(bad, cap.lights); }, "image 4: size 6x3");
    bad = views;
    bad[2].channels = 1;
    expectError([&] { fitPtm(bad, cap.lights); }, "image 2 has 1 channels");
    Fitter f(6, 4, cap.lights, opts(PtmFormat::Lrgb));
    f.add(0, views[0]);
    expectError([&] { f.add(0, views[0].rows(1, 2), 1); }, "row 1 added twice");
    expectError([&] { f.add(8, views[0]); }, "index 8");
    expectError([&] { f.finish(); }, "image 1: row 0 was never added");
    auto o = opts(PtmFormat::Lrgb);
    o.trimDark = 2, o.trimBright = 1;
    expectError([&] { Fitter(6, 4, cap.lights, o); }, "fewer than 6");
}

TEST(FitQuality, ReportMatchesDirectComputationAndLeaveOneOutIsExactForRgb) {
    const auto cap = ::ptm::test::lambertCapture(10, 6, 10, 0.02, 8);
    const auto views = cap.views();
    const Ptm fit = fitPtm(views, cap.lights, opts(PtmFormat::Rgb));
    const FitReport r = evaluateFit(fit, views, cap.lights, opts(PtmFormat::Rgb), true, true);
    ASSERT_EQ(r.imageRmse.size(), 10u);
    ASSERT_EQ(r.errorImage.size(), 60u);
    double total = 0;
    for (int i = 0; i < 10; ++i) {
        // Per-image RMSE computed directly.
        const double sse = rgbSse(fit, cap.images[std::size_t(i)], cap.lights[std::size_t(i)]);
        EXPECT_NEAR(r.imageRmse[std::size_t(i)], std::sqrt(sse / 180), 1e-6);
        total += sse;
        // Leave-one-out: refit without image i, error at image i.
        std::vector<ImageView> v;
        std::vector<Vec3> l;
        for (int j = 0; j < 10; ++j)
            if (j != i) v.push_back(views[std::size_t(j)]), l.push_back(cap.lights[std::size_t(j)]);
        const Ptm without = fitPtm(v, l, opts(PtmFormat::Rgb));
        const double looSse = rgbSse(without, cap.images[std::size_t(i)], cap.lights[std::size_t(i)]);
        EXPECT_NEAR(r.leaveOneOutRmse[std::size_t(i)], std::sqrt(looSse / 180), 1e-4 * (1 + std::sqrt(looSse / 180)));
        EXPECT_GT(r.leaveOneOutRmse[std::size_t(i)], r.imageRmse[std::size_t(i)]);
    }
    EXPECT_NEAR(r.rmse, std::sqrt(total / 1800), 1e-6);
}

TEST(FitQuality, LrgbLeaveOneOutIsCloseToARefit) {
    const auto cap = ::ptm::test::lambertCapture(12, 6, 12, 0.02, 9);
    const auto views = cap.views();
    const auto o = opts(PtmFormat::Lrgb);
    const FitReport r = evaluateFit(fitPtm(views, cap.lights, o), views, cap.lights, o, true);
    for (int i : {0, 5, 11}) {
        std::vector<ImageView> v;
        std::vector<Vec3> l;
        for (int j = 0; j < 12; ++j)
            if (j != i) v.push_back(views[std::size_t(j)]), l.push_back(cap.lights[std::size_t(j)]);
        const Ptm without = fitPtm(v, l, o);
        double sse = 0;
        for (std::size_t q = 0; q < without.pixelCount(); ++q) {
            float a[6];
            for (int k = 0; k < 6; ++k) a[k] = without.plane(k)[q];
            const double L = biquad(a, cap.lights[std::size_t(i)]);
            for (int c = 0; c < 3; ++c) {
                const double e = cap.images[std::size_t(i)][q * 3 + c] - without.plane(6 + c)[q] * L;
                sse += e * e;
            }
        }
        const double exact = std::sqrt(sse / (without.pixelCount() * 3.0));
        EXPECT_NEAR(r.leaveOneOutRmse[std::size_t(i)], exact, 0.1 * exact) << "image " << i;
    }
    // Six lights leave nothing to predict with.
    const auto six = ::ptm::test::lambertCapture(4, 4, 6, 0.0, 1);
    EXPECT_THROW(FitEvaluator(fitPtm(six.views(), six.lights, o), six.lights, o, true, false), Error);
}
