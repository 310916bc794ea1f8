// SPDX-License-Identifier: Apache-2.0
// HSH fitting and writing on synthetic captures: recovery of known coefficients, the file as
// written read back by the library and by the reference implementation, streaming and thread
// independence, trimming, and bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <random>

#include "fit_helpers.hpp"
#include "hsh_reference.hpp"
#include "ptm/error.hpp"
#include "ptm/file_io.hpp"
#include "ptm/format.hpp"
#include "ptm/hsh_fit.hpp"
#include "simd/simd.hpp"
#include "ptm_test/test_data.hpp"
#include "ptm_test/temp_dir.hpp"

using namespace ptm;

namespace {

// Float photos of pixels whose band b is Σ_t coeff(p, b, t)·H_t, smooth coefficients of the size
// real objects have (a constant term near 1, the others up to ±0.3), plus optional noise.
struct HshCapture {
    int width = 0, height = 0, terms = 9;
    std::vector<Vec3> lights;
    std::vector<double> truth;  // per pixel, band, term
    std::vector<std::vector<float>> images;
    std::vector<ImageView> views() const {
        std::vector<ImageView> v;
        for (const auto& im : images) v.push_back(ImageView::packed(im.data(), width, height, 3, SampleType::F32));
        return v;
    }
};

HshCapture makeCapture(int w, int h, int n, int terms, double noise, unsigned seed) {
    HshCapture c;
    c.width = w, c.height = h, c.terms = terms;
    c.lights = ::ptm::test::spreadLights(n);
    std::mt19937 rng(seed);
    std::normal_distribution<double> gauss(0.0, noise);
    c.truth.resize(std::size_t(w) * h * 3 * terms);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            for (int b = 0; b < 3; ++b)
                for (int t = 0; t < terms; ++t)
                    c.truth[((std::size_t(y) * w + x) * 3 + b) * terms + t] =
                        t == 0 ? 0.9 + 0.3 * std::sin(0.2 * x + b)
                               : 0.3 * std::sin(0.13 * x * (t + 1) + 0.17 * y + b + t) / (1 + t / 3.0);
    for (const auto& l : c.lights) {
        const auto hb = ::ptm::test::basis(l);
        std::vector<float> im(std::size_t(w) * h * 3);
        for (std::size_t p = 0; p < std::size_t(w) * h; ++p)
            for (int b = 0; b < 3; ++b) {
                double v = noise > 0 ? gauss(rng) : 0.0;
                for (int t = 0; t < terms; ++t) v += c.truth[(p * 3 + b) * terms + t] * hb[std::size_t(t)];
                im[p * 3 + b] = float(v);
            }
        c.images.push_back(std::move(im));
    }
    return c;
}

HshFitParams orderParams(int order) {
    HshFitParams o;
    o.order = order;
    return o;
}

}  // namespace

TEST(HshFit, RecoversKnownCoefficientsToTheByteGrid) {
    for (int order : {2, 3}) {
        const int terms = order == 2 ? 4 : 9;
        const HshCapture c = makeCapture(40, 30, 16, terms, 0.0, 1);
        const HshFit fit = fitHsh(c.views(), c.lights, orderParams(order));
        ASSERT_EQ(fit.rti.terms, terms);
        // Noise-free data: plain least squares is exact, so the ridge chosen is (nearly) none and
        // every coefficient lands within a byte step (plus the step refinement) of the truth.
        EXPECT_LE(fit.summary.ridge, 1e-3) << order;
        double worst = 0;
        for (int y = 0; y < c.height; ++y)
            for (int x = 0; x < c.width; ++x)
                for (int b = 0; b < 3; ++b)
                    for (int t = 0; t < terms; ++t) {
                        const double step = fit.rti.scale[std::size_t(t)] / 255;
                        const double e = std::fabs(fit.rti.at(b, t, x, y) -
                                                   c.truth[((std::size_t(y) * c.width + x) * 3 + b) * terms + t]);
                        worst = std::max(worst, e / step);
                    }
        EXPECT_LE(worst, 2.5) << order;
        EXPECT_LT(fit.summary.writtenRmse, 1.0 / 255) << order;
        EXPECT_LT(fit.summary.floatRmse, 1e-4) << order;
    }
}

TEST(HshFit, TheFileAsWrittenIsTheFitAndTheReferenceAgrees) {
    const HshCapture c = makeCapture(33, 21, 20, 9, 0.01, 2);
    const HshFit fit = fitHsh(c.views(), c.lights, orderParams(3));
    const ::ptm::test::TempDir dir("hsh-roundtrip");
    const std::string path = (dir / "a.rti").string();
    writeRti(path, fit.rti);
    const Rti back = readRti(path);
    ASSERT_EQ(back.width, 33);
    ASSERT_EQ(back.height, 21);
    ASSERT_EQ(back.terms, 9);
    EXPECT_EQ(back.coeffs, fit.rti.coeffs);  // bit-identical: the fit's values are the file's
    EXPECT_EQ(back.scale, fit.rti.scale);
    EXPECT_EQ(back.bias, fit.rti.bias);
    // Writing what was read gives the same bytes.
    writeRti((dir / "b.rti").string(), back);
    EXPECT_EQ(readFileBytes(path), readFileBytes((dir / "b.rti").string()));
    // The reference reader and relighting see the same image as relightFloat.
    const ::ptm::test::File ref = ::ptm::test::read(path);
    const auto relit = relightFloat(back, c.lights[3]);
    const auto h = ::ptm::test::basis(c.lights[3]);
    double worst = 0;
    for (int y = 0; y < 21; ++y)
        for (int x = 0; x < 33; ++x)
            for (int b = 0; b < 3; ++b)
                worst = std::max(
                    worst, std::fabs(::ptm::test::relight(ref, x, y, b, h) - relit[(std::size_t(y) * 33 + x) * 3 + b]));
    EXPECT_LT(worst, 1e-5);
    // The evaluator's error of the file against the photos matches the reference's.
    HshEvaluator ev(back, c.lights, orderParams(3));
    const auto views = c.views();
    for (int i = 0; i < 20; ++i) ev.add(i, views[std::size_t(i)]);
    double sse = 0;
    for (int i = 0; i < 20; ++i) {
        const auto hi = ::ptm::test::basis(c.lights[std::size_t(i)]);
        for (int y = 0; y < 21; ++y)
            for (int x = 0; x < 33; ++x)
                for (int b = 0; b < 3; ++b) {
                    const double e = ::ptm::test::relight(ref, x, y, b, hi) -
                                     c.images[std::size_t(i)][(std::size_t(y) * 33 + x) * 3 + b];
                    sse += e * e;
                }
    }
    EXPECT_NEAR(ev.report().rmse, std::sqrt(sse / (20.0 * 33 * 21 * 3)), 1e-6);
    std::filesystem::remove_all(dir);
}

TEST(HshFit, StreamingAndThreadCountGiveIdenticalBytes) {
    const HshCapture c = makeCapture(70, 45, 14, 9, 0.02, 3);
    const auto views = c.views();
    HshFitParams one = orderParams(3), two = orderParams(3);
    one.exec.threads = 1, two.exec.threads = 2;
    const auto all = encodeRti(fitHsh(views, c.lights, one).rti);
    EXPECT_EQ(all, encodeRti(fitHsh(views, c.lights, two).rti));
    // Band by band (all images' rows y..y+9, then the next band) through add().
    HshFitter f(70, 45, c.lights, two);
    for (int y = 0; y < 45; y += 9)
        for (int i = 0; i < 14; ++i) f.add(i, views[std::size_t(i)].rows(y, std::min(9, 45 - y)), y);
    EXPECT_EQ(all, encodeRti(f.finish().rti));
    // Trimmed fits too.
    one.trimBright = two.trimBright = 1;
    EXPECT_EQ(encodeRti(fitHsh(views, c.lights, one).rti), encodeRti(fitHsh(views, c.lights, two).rti));
}

// The capture as 8-bit photos (what cameras give, and what the fitter keeps as 16-bit whitened
// sums) and as floats holding exactly the same samples (kept as float sums).
struct ByteCapture {
    std::vector<std::vector<std::uint8_t>> bytes;
    std::vector<std::vector<float>> floats;
    std::vector<ImageView> byteViews, floatViews;
};
ByteCapture toBytes(const HshCapture& c) {
    ByteCapture b;
    for (const auto& im : c.images) {
        auto& out = b.bytes.emplace_back(im.size());
        auto& f = b.floats.emplace_back(im.size());
        for (std::size_t k = 0; k < im.size(); ++k) {
            out[k] = std::uint8_t(std::lround(std::clamp(double(im[k]), 0.0, 1.0) * 255));
            f[k] = float(out[k]) / 255.0f;
        }
    }
    for (std::size_t i = 0; i < b.bytes.size(); ++i) {
        b.byteViews.push_back(ImageView::packed(b.bytes[i].data(), c.width, c.height, 3, SampleType::U8));
        b.floatViews.push_back(ImageView::packed(b.floats[i].data(), c.width, c.height, 3, SampleType::F32));
    }
    return b;
}

TEST(HshFit, SixteenBitSumsGiveIdenticalBytesForEveryThreadCountAndRowOrder) {
    const HshCapture c = makeCapture(70, 45, 14, 9, 0.02, 5);
    const ByteCapture b = toBytes(c);
    for (int order : {2, 3}) {
        HshFitParams one = orderParams(order), two = orderParams(order);
        one.exec.threads = 1, two.exec.threads = 2;
        const auto all = encodeRti(fitHsh(b.byteViews, c.lights, one).rti);
        EXPECT_EQ(all, encodeRti(fitHsh(b.byteViews, c.lights, two).rti));
        // Photo by photo, bands of 9 rows (each row waits in float staging for its last photo).
        HshFitter bands(70, 45, c.lights, two);
        for (int y = 0; y < 45; y += 9)
            for (int i = 0; i < 14; ++i) bands.add(i, b.byteViews[std::size_t(i)].rows(y, std::min(9, 45 - y)), y);
        EXPECT_EQ(all, encodeRti(bands.finish().rti)) << "order " << order;
        // Whole photos one after the other.
        HshFitter photos(70, 45, c.lights, one);
        for (int i = 0; i < 14; ++i) photos.add(i, b.byteViews[std::size_t(i)]);
        EXPECT_EQ(all, encodeRti(photos.finish().rti)) << "order " << order;
        one.trimBright = two.trimBright = 1;
        EXPECT_EQ(encodeRti(fitHsh(b.byteViews, c.lights, one).rti), encodeRti(fitHsh(b.byteViews, c.lights, two).rti));
    }
    // Gray photos: the fit of RGB photos whose three channels are that gray.
    std::vector<std::vector<std::uint8_t>> gray, rgb;
    std::vector<ImageView> grayViews, rgbViews;
    for (const auto& im : b.bytes) {
        auto& g = gray.emplace_back(im.size() / 3);
        auto& r = rgb.emplace_back(im.size());
        for (std::size_t p = 0; p < g.size(); ++p) g[p] = im[3 * p + 1], r[3 * p] = r[3 * p + 1] = r[3 * p + 2] = g[p];
    }
    for (std::size_t i = 0; i < gray.size(); ++i) {
        grayViews.push_back(ImageView::packed(gray[i].data(), 70, 45, 1, SampleType::U8));
        rgbViews.push_back(ImageView::packed(rgb[i].data(), 70, 45, 3, SampleType::U8));
    }
    EXPECT_EQ(encodeRti(fitHsh(grayViews, c.lights, orderParams(3)).rti),
              encodeRti(fitHsh(rgbViews, c.lights, orderParams(3)).rti));
}

// The 16-bit sums' rounding is bounded (at most 0.012 levels of 255 in quadrature on a
// least-squares fit's error at the input lights): the same samples through float sums give
// files of the same error, relit against the photos, and the same predicted errors.
TEST(HshFit, SixteenBitSumsAreWithinTheirBoundOfFloatSums) {
    const HshCapture c = makeCapture(64, 48, 16, 9, 0.01, 7);
    const ByteCapture b = toBytes(c);
    for (int order : {2, 3}) {
        HshFitParams opt = orderParams(order);
        opt.ridges = {0.0, 1e-3};
        const HshFit packed = fitHsh(b.byteViews, c.lights, opt), floats = fitHsh(b.floatViews, c.lights, opt);
        EXPECT_NEAR(packed.summary.leastSquaresRmse, floats.summary.leastSquaresRmse,
                    2e-3 * floats.summary.leastSquaresRmse)
            << "order " << order;
        EXPECT_NEAR(packed.summary.floatRmse, floats.summary.floatRmse, 2e-3 * floats.summary.floatRmse);
        auto written = [&](const Rti& rti) {
            HshEvaluator ev(rti, c.lights, opt);
            for (int i = 0; i < 16; ++i) ev.add(i, b.floatViews[std::size_t(i)]);
            return ev.report().rmse * 255;
        };
        const double wp = written(packed.rti), wf = written(floats.rti);
        EXPECT_NEAR(wp, wf, 0.01 * wf) << "order " << order << ": written files " << wp << " vs " << wf << " levels";
    }
    // An integer photo after float ones is fine (float sums); a float photo after integer ones is not.
    HshFitter f(64, 48, c.lights, orderParams(3));
    f.add(0, b.byteViews[0]);
    EXPECT_THROW(f.add(1, b.floatViews[1]), Error);
}

// finishFile writes the bytes finish() decodes, and the same at every SIMD level (the
// quantisation kernel, rti/hsh_kernels.cpp, is built without FMA contraction) and thread count,
// on an image of two chunks of every pass.
TEST(HshFit, FinishFileGivesTheSameBytesAtEverySimdLevel) {
    const HshCapture c = makeCapture(180, 100, 16, 9, 0.02, 7);
    const auto views = c.views();
    for (int order : {2, 3}) {
        auto fileAt = [&](simd::Level level, int threads) {
            simd::ForceLevel force(level);
            HshFitParams opt = orderParams(order);
            opt.exec.threads = threads;
            HshFitter f(180, 100, c.lights, opt);
            f.addAll(views, 0);
            return f.finishFile();
        };
        const HshFitFile scalar = fileAt(simd::Level::Scalar, 1);
        const HshFit decoded = fitHsh(views, c.lights, orderParams(order));
        EXPECT_EQ(scalar.bytes, encodeRti(decoded.rti)) << order;
        EXPECT_EQ(scalar.summary.writtenRmse, decoded.summary.writtenRmse) << order;
        EXPECT_GT(scalar.summary.writtenRmse, scalar.summary.floatRmse * 0.999) << order;
        EXPECT_GE(scalar.summary.floatRmse, scalar.summary.leastSquaresRmse * 0.999) << order;
        for (int l = 1; l < simd::kLevels; ++l) {
            if (!simd::supported(simd::Level(l))) continue;
            EXPECT_EQ(fileAt(simd::Level(l), 2).bytes, scalar.bytes)
                << simd::name(simd::Level(l)) << " order " << order;
        }
    }
}

TEST(HshFit, TrimmingRemovesHighlights) {
    HshCapture c = makeCapture(24, 16, 16, 9, 0.0, 4);
    // One saturated highlight per pixel, in a different photo for each pixel.
    for (std::size_t p = 0; p < 24 * 16; ++p)
        for (int b = 0; b < 3; ++b) c.images[p % 16][p * 3 + b] = 3.0f;
    HshFitParams plain = orderParams(3), trimmed = orderParams(3);
    trimmed.trimBright = 1;
    auto coeffError = [&](const Rti& r) {
        double s = 0;
        for (std::size_t p = 0; p < 24 * 16; ++p)
            for (int b = 0; b < 3; ++b)
                for (int t = 0; t < 9; ++t) {
                    const double e = r.coeffs[std::size_t(b * 9 + t) * 24 * 16 + p] - c.truth[(p * 3 + b) * 9 + t];
                    s += e * e;
                }
        return std::sqrt(s / (24 * 16 * 27));
    };
    const double ep = coeffError(fitHsh(c.views(), c.lights, plain).rti);
    const double et = coeffError(fitHsh(c.views(), c.lights, trimmed).rti);
    EXPECT_LT(et, 0.02);
    EXPECT_GT(ep, 5 * et);
}

TEST(HshFit, BlackBackgroundsAndGrayPhotosGiveFiniteFiles) {
    const auto lights = ::ptm::test::spreadLights(12);
    std::vector<std::vector<std::uint8_t>> photos(12, std::vector<std::uint8_t>(16 * 8, 0));
    for (int i = 0; i < 12; ++i) photos[std::size_t(i)][5] = std::uint8_t(10 * i);
    std::vector<ImageView> views;
    for (const auto& p : photos) views.push_back(ImageView::packed(p.data(), 16, 8, 1, SampleType::U8));
    const HshFit fit = fitHsh(views, lights, orderParams(3));
    for (float v : fit.rti.coeffs) ASSERT_TRUE(std::isfinite(v));
    EXPECT_EQ(fit.rti.at(0, 0, 5, 0), fit.rti.at(2, 0, 5, 0));  // gray: the same in every band
    EXPECT_NO_THROW(encodeRti(fit.rti));
}

TEST(HshFit, BadInputIsRejectedClearly) {
    const auto lights = ::ptm::test::spreadLights(12);
    EXPECT_THROW(HshFitter(8, 8, lights, orderParams(4)), Error);
    EXPECT_THROW(HshFitter(8, 8, lights, orderParams(1)), Error);
    EXPECT_THROW(HshFitter(0, 8, lights, orderParams(3)), Error);
    HshFitParams trim = orderParams(3);
    trim.trimDark = 2, trim.trimBright = 2;  // 8 left for 9 terms
    EXPECT_THROW(HshFitter(8, 8, lights, trim), Error);
    trim.trimDark = 1, trim.trimBright = 2;
    EXPECT_NO_THROW(HshFitter(8, 8, lights, trim));
    HshFitParams gains = orderParams(2);
    gains.gains = {1, 2};
    EXPECT_THROW(HshFitter(8, 8, lights, gains), Error);
    HshFitParams ridge = orderParams(2);
    ridge.ridges = {0.1, -1};
    EXPECT_THROW(HshFitter(8, 8, lights, ridge), Error);
    ridge.ridges = {NAN};
    EXPECT_THROW(HshFitter(8, 8, lights, ridge), Error);

    std::vector<float> px(8 * 8 * 3, 0.5f);
    const ImageView v = ImageView::packed(px.data(), 8, 8, 3, SampleType::F32);
    HshFitter f(8, 8, lights, orderParams(3));
    EXPECT_THROW(f.add(12, v), Error);
    EXPECT_THROW(f.add(0, v, 1), Error);  // past the bottom
    f.add(0, v);
    EXPECT_THROW(f.add(0, v), Error);  // twice
    EXPECT_THROW(f.finish(), Error);   // images 1..11 missing
    HshFitter t(8, 8, lights, trim);
    EXPECT_THROW(t.add(0, v), Error);  // trimmed: addAll only
    EXPECT_THROW(fitHsh(std::vector<ImageView>(3, v), lights, orderParams(3)), Error);
}

TEST(HshWrite, MalformedImagesAreRejectedAndLeaveNoFile) {
    Rti r;
    r.width = 2, r.height = 2, r.bands = 3, r.terms = 9;
    r.coeffs.assign(2 * 2 * 3 * 9, 0.25f);
    EXPECT_NO_THROW(encodeRti(r));
    Rti bad = r;
    bad.terms = 6;
    EXPECT_THROW(encodeRti(bad), Error);
    bad = r, bad.bands = 2;  // 1 (gray) and 3 are the band counts a file holds
    EXPECT_THROW(encodeRti(bad), Error);
    bad = r, bad.coeffs.pop_back();
    EXPECT_THROW(encodeRti(bad), Error);
    bad = r, bad.coeffs[7] = NAN;
    EXPECT_THROW(encodeRti(bad), Error);
    bad = r, bad.scale = {1, 1};
    EXPECT_THROW(encodeRti(bad), Error);
    bad = r, bad.scale.assign(9, 1.0f), bad.bias.assign(9, INFINITY);
    EXPECT_THROW(encodeRti(bad), Error);
    bad = r, bad.width = 0;
    EXPECT_THROW(encodeRti(bad), Error);

    const ::ptm::test::TempDir dir("hsh-write-bad");
    const std::string path = (dir / "x.rti").string();
    bad = r, bad.coeffs[3] = NAN;
    try {
        writeRti(path, bad);
        FAIL() << "no error";
    } catch (const Error& e) {
        EXPECT_EQ(e.file(), path);
    }
    EXPECT_TRUE(std::filesystem::is_empty(dir));  // nothing, not even a temporary file
    EXPECT_THROW(writeRti((dir / "missing" / "x.rti").string(), r), Error);
    // A flat image (every term constant) has zero scales and reads back exactly.
    writeRti(path, r);
    const Rti back = readRti(path);
    EXPECT_EQ(back.coeffs, r.coeffs);
    std::filesystem::remove_all(dir);
}

// A Lambertian relief (normals tilted up to 25°, band albedos 0.8·(0.6 + 0.2·b)) under 30
// lights, fitted as HSH of order 3.
struct LambertianRelief {
    int width = 24, height = 16;
    std::vector<Vec3> normals;
    Rti rti;
    static double albedo(int band) { return 0.8 * (0.6 + 0.2 * band); }
};

LambertianRelief fitLambertianRelief() {
    LambertianRelief r;
    const int w = r.width, h = r.height;
    const auto lights = ::ptm::test::spreadLights(30);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const double tilt = 25.0 * M_PI / 180 * (x + 0.5) / w, az = 2 * M_PI * (y + 0.5) / h;
            r.normals.push_back(
                {float(std::sin(tilt) * std::cos(az)), float(std::sin(tilt) * std::sin(az)), float(std::cos(tilt))});
        }
    std::vector<std::vector<float>> images;
    std::vector<ImageView> views;
    for (const auto& l : lights) {
        std::vector<float> im(std::size_t(w) * h * 3);
        for (std::size_t p = 0; p < r.normals.size(); ++p) {
            const Vec3& n = r.normals[p];
            const double d = std::max(0.0, double(n.x) * l.x + double(n.y) * l.y + double(n.z) * l.z);
            for (int b = 0; b < 3; ++b) im[p * 3 + b] = float(d * LambertianRelief::albedo(b));
        }
        images.push_back(std::move(im));
    }
    for (const auto& im : images) views.push_back(ImageView::packed(im.data(), w, h, 3, SampleType::F32));
    r.rti = fitHsh(views, lights, orderParams(3)).rti;
    return r;
}

TEST(HshNormals, LambertianSurfacesGiveTheirNormals) {
    const LambertianRelief relief = fitLambertianRelief();
    const Rti& rti = relief.rti;
    const std::vector<Vec3>& truth = relief.normals;
    const std::vector<float> n = computeNormals(rti);
    double worst = 0;
    for (std::size_t p = 0; p < truth.size(); ++p) {
        const double dot = n[3 * p] * truth[p].x + n[3 * p + 1] * truth[p].y + n[3 * p + 2] * truth[p].z;
        worst = std::max(worst, std::acos(std::min(1.0, dot)) * 180 / M_PI);
    }
    EXPECT_LT(worst, 3.0);
    // Black pixels face the camera; a malformed image is refused.
    Rti black = rti;
    std::fill(black.coeffs.begin(), black.coeffs.end(), 0.0f);
    EXPECT_EQ(computeNormals(black)[2], 1.0f);
    black.coeffs.pop_back();
    EXPECT_THROW(computeNormals(black), Error);
}

// --- relighting a fitted HSH in the enhancement modes --------------------------------------------

namespace {
RelightParams modeParams(RelightMode mode) {
    RelightParams p;
    p.mode = mode;
    return p;
}
double luminance(const float* rgb) { return 0.299 * rgb[0] + 0.587 * rgb[1] + 0.114 * rgb[2]; }
}  // namespace

TEST(HshModes, DiffuseGainOneIsTheDefaultRendering) {
    const Rti rti = fitLambertianRelief().rti;
    RelightParams p = modeParams(RelightMode::DiffuseGain);
    p.gain = 1;
    for (const Vec3 light : {Vec3{0, 0, 1}, Vec3{0.5f, -0.3f, 0.8f}, Vec3{-0.9f, 0.1f, 0.2f}}) {
        const std::vector<float> gained = relightFloat(rti, light, p), plain = relightFloat(rti, light);
        ASSERT_EQ(gained.size(), plain.size());
        for (std::size_t k = 0; k < plain.size(); ++k) ASSERT_NEAR(gained[k], plain[k], 1e-6f) << k;
        EXPECT_EQ(relight8(rti, light, p).pixels, relight8(rti, light).pixels);
    }
}

TEST(HshModes, DiffuseGainSteepensTheFalloffAwayFromTheNormal) {
    // L' = g·L + (1−g)·T with T the tangent plane at the normal: under the normal's own light the
    // rendering is unchanged; elsewhere a Lambertian pixel (its maximum at the normal, so T about
    // constant, f(n) = albedo) gets g·f(l) + (1−g)·albedo, darker than the default.
    const LambertianRelief relief = fitLambertianRelief();
    RelightParams p = modeParams(RelightMode::DiffuseGain);
    p.gain = 3;
    const std::size_t px = std::size_t(8) * relief.width + 20;  // a pixel tilted ~21°
    const Vec3 n = relief.normals[px];
    const std::vector<float> atNormal = relightFloat(relief.rti, n, p), plainAtNormal = relightFloat(relief.rti, n);
    const Vec3 oblique = normalized({n.x + 0.5f, n.y - 0.3f, n.z});
    const std::vector<float> gained = relightFloat(relief.rti, oblique, p), plain = relightFloat(relief.rti, oblique);
    const double cosine = n.x * oblique.x + n.y * oblique.y + n.z * oblique.z;
    for (int b = 0; b < 3; ++b) {
        const double albedo = LambertianRelief::albedo(b);
        EXPECT_NEAR(atNormal[px * 3 + b], plainAtNormal[px * 3 + b], 0.01 * albedo) << b;
        EXPECT_NEAR(plain[px * 3 + b], albedo * cosine, 0.02) << b;  // the fit itself
        EXPECT_NEAR(gained[px * 3 + b], 3 * albedo * cosine - 2 * albedo, 0.06) << b;
        EXPECT_LT(gained[px * 3 + b], plain[px * 3 + b] - 0.1 * albedo) << b;
    }
}

TEST(HshModes, DiffuseGainKeepsTheTangentPlaneAtTheNormal) {
    // (out − g·f) / (1 − g) is the tangent plane T of f at the normal: its change between two
    // lights either side of the normal is f's own central difference there. A relief with a
    // term added so that f's gradient at the normal is far from zero.
    const LambertianRelief relief = fitLambertianRelief();
    Rti rti = relief.rti;
    for (std::size_t k = 0; k < rti.pixelCount(); ++k) rti.coeffs[5 * rti.pixelCount() + k] += 0.1f;  // R, H5
    const std::vector<float> normals = computeNormals(rti);
    RelightParams p = modeParams(RelightMode::DiffuseGain);
    p.gain = 2;
    const std::size_t px = std::size_t(5) * relief.width + 12;
    const float* n = &normals[px * 3];
    const double d = 0.05;
    auto above = [](double u, double v) { return Vec3{float(u), float(v), float(std::sqrt(1 - u * u - v * v))}; };
    const Vec3 lo = above(n[0] - d, n[1]), hi = above(n[0] + d, n[1]);
    const auto tangent = [&](Vec3 l, int b) {
        const float out = relightFloat(rti, l, p)[px * 3 + b], f = relightFloat(rti, l)[px * 3 + b];
        EXPECT_TRUE(out > 0 && out < 1 && f > 0 && f < 1) << "unclamped " << out << " " << f;
        return (out - p.gain * f) / (1 - p.gain);
    };
    const double change = tangent(hi, 0) - tangent(lo, 0);
    const double want = relightFloat(rti, hi)[px * 3] - relightFloat(rti, lo)[px * 3];
    EXPECT_GT(std::abs(want), 0.015);  // 0.0197: the plane is far from flat
    EXPECT_NEAR(change, want, 2e-3);
}

TEST(HshModes, SpecularHighlightWhereTheNormalReflectsTheLight) {
    const LambertianRelief relief = fitLambertianRelief();
    const std::vector<float> normals = computeNormals(relief.rti);
    RelightParams p = modeParams(RelightMode::Specular);
    p.kd = 0;  // the highlight alone: ks·max(0, n·H)^e·Y
    const std::size_t px = std::size_t(4) * relief.width + 18;
    const float* n = &normals[px * 3];
    // The viewer (0, 0, 1) mirrored about the HSH normal: H = n there.
    const Vec3 light{2 * n[2] * n[0], 2 * n[2] * n[1], 2 * n[2] * n[2] - 1};
    const std::vector<float> spec = relightFloat(relief.rti, light, p), plain = relightFloat(relief.rti, light);
    for (int b = 0; b < 3; ++b) EXPECT_NEAR(spec[px * 3 + b], p.ks * luminance(&plain[px * 3]), 1e-4) << b;
    // The highlight is sharpest there: the pixel with the largest highlight/luminance ratio has
    // (within the fit's accuracy) the true normal that reflects the light.
    std::size_t best = 0;
    double bestRatio = -1;
    for (std::size_t q = 0; q < relief.normals.size(); ++q) {
        const double y = luminance(&plain[q * 3]);
        if (y < 0.05) continue;
        const double ratio = spec[q * 3] / (p.ks * y);
        if (ratio > bestRatio) bestRatio = ratio, best = q;
    }
    const Vec3 t = relief.normals[best];
    const double angle = std::acos(std::min(1.0, double(t.x * n[0] + t.y * n[1] + t.z * n[2]))) * 180 / M_PI;
    EXPECT_LT(angle, 4.0) << "best pixel " << best << " ratio " << bestRatio;
    // Far from the mirror direction the highlight vanishes; kd weighs the plain rendering.
    const std::size_t flat = 0;  // tilted ~0.5°: n·H ≈ cos 19°, and 0.95^75 ≈ 0.015
    EXPECT_LT(spec[flat * 3], 0.03 * p.ks * luminance(&plain[flat * 3]));
    p.kd = 0.4f;
    const std::vector<float> mixed = relightFloat(relief.rti, light, p);
    EXPECT_NEAR(mixed[flat * 3 + 1], 0.4 * plain[flat * 3 + 1] + spec[flat * 3 + 1], 1e-5);
    // Straight down there is no half vector and no highlight.
    p.kd = 0;
    for (float v : relightFloat(relief.rti, {0, 0, -1}, p)) ASSERT_EQ(v, 0.0f);
}

TEST(HshModes, NormalsModeShowsRtiNormals) {
    const Rti rti = fitLambertianRelief().rti;
    const std::vector<float> n = computeNormals(rti);
    const std::vector<float> shown = relightFloat(rti, {0.3f, 0.2f, 0.9f}, modeParams(RelightMode::Normals));
    ASSERT_EQ(shown.size(), n.size());
    for (std::size_t k = 0; k < n.size(); ++k) ASSERT_EQ(shown[k], (n[k] + 1) * 0.5f) << k;
    // The light is ignored.
    EXPECT_EQ(relightFloat(rti, {-0.7f, 0.1f, 0.2f}, modeParams(RelightMode::Normals)), shown);
}

TEST(HshModes, ResultsDoNotDependOnThreadsAndBytesRoundTheFloats) {
    const Rti rti = fitLambertianRelief().rti;
    Exec one, two;
    one.threads = 1, two.threads = 2;
    for (const RelightMode mode : {RelightMode::DiffuseGain, RelightMode::Specular, RelightMode::Normals}) {
        const std::vector<float> f = relightFloat(rti, {0.4f, -0.2f, 0.8f}, modeParams(mode), one);
        EXPECT_EQ(f, relightFloat(rti, {0.4f, -0.2f, 0.8f}, modeParams(mode), two));
        const std::vector<std::uint8_t> b = relight8(rti, {0.4f, -0.2f, 0.8f}, modeParams(mode), two).pixels;
        ASSERT_EQ(b.size(), f.size());
        for (std::size_t k = 0; k < f.size(); ++k) ASSERT_EQ(b[k], std::uint8_t(f[k] * 255.0f + 0.5f)) << k;
    }
}

TEST(HshModes, BadInputIsRefused) {
    Rti rti = fitLambertianRelief().rti;
    RelightParams p = modeParams(RelightMode::Specular);
    p.exponent = -1;
    EXPECT_THROW(relightFloat(rti, {0, 0, 1}, p), Error);
    p = modeParams(RelightMode::DiffuseGain);
    p.gain = std::nanf("");
    EXPECT_THROW(relightFloat(rti, {0, 0, 1}, p), Error);
    p = modeParams(RelightMode::Default);
    p.ks = INFINITY;
    EXPECT_THROW(relight8(rti, {0, 0, 1}, p), Error);  // checked in the default mode too
    p = modeParams(RelightMode(42));
    EXPECT_THROW(relightFloat(rti, {0, 0, 1}, p), Error);
    for (const RelightMode mode : {RelightMode::DiffuseGain, RelightMode::Specular, RelightMode::Normals}) {
        EXPECT_THROW(relightFloat(rti, {0, 0, 0}, modeParams(mode)), Error);
        EXPECT_THROW(relightFloat(rti, {NAN, 0, 1}, modeParams(mode)), Error);
    }
    Rti broken = rti;
    broken.coeffs.pop_back();
    EXPECT_THROW(relightFloat(broken, {0, 0, 1}, modeParams(RelightMode::Specular)), Error);
    broken = rti;
    broken.bands = 2;
    EXPECT_THROW(relightFloat(broken, {0, 0, 1}, modeParams(RelightMode::Normals)), Error);
}
