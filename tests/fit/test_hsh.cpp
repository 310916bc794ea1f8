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
#include "ptm/format.hpp"
#include "ptm/hsh_fit.hpp"
#include "test_data.hpp"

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
    c.lights = fittest::spreadLights(n);
    std::mt19937 rng(seed);
    std::normal_distribution<double> gauss(0.0, noise);
    c.truth.resize(std::size_t(w) * h * 3 * terms);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            for (int b = 0; b < 3; ++b)
                for (int t = 0; t < terms; ++t)
                    c.truth[((std::size_t(y) * w + x) * 3 + b) * terms + t] =
                        t == 0 ? 0.9 + 0.3 * std::sin(0.2 * x + b) : 0.3 * std::sin(0.13 * x * (t + 1) + 0.17 * y + b + t) / (1 + t / 3.0);
    for (const auto& l : c.lights) {
        const auto hb = hshref::basis(l);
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

HshFitOptions orderOptions(int order) {
    HshFitOptions o;
    o.order = order;
    return o;
}

}  // namespace

TEST(HshFit, RecoversKnownCoefficientsToTheByteGrid) {
    for (int order : {2, 3}) {
        const int terms = order == 2 ? 4 : 9;
        const HshCapture c = makeCapture(40, 30, 16, terms, 0.0, 1);
        const HshFit fit = fitHsh(c.views(), c.lights, orderOptions(order));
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
                        const double e = std::fabs(fit.rti.at(b, t, x, y) - c.truth[((std::size_t(y) * c.width + x) * 3 + b) * terms + t]);
                        worst = std::max(worst, e / step);
                    }
        EXPECT_LE(worst, 2.5) << order;
        EXPECT_LT(fit.summary.writtenRmse, 1.0 / 255) << order;
        EXPECT_LT(fit.summary.floatRmse, 1e-4) << order;
    }
}

TEST(HshFit, TheFileAsWrittenIsTheFitAndTheReferenceAgrees) {
    const HshCapture c = makeCapture(33, 21, 20, 9, 0.01, 2);
    const HshFit fit = fitHsh(c.views(), c.lights, orderOptions(3));
    const auto dir = test::tempDir("hsh-roundtrip");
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
    // The reference reader and relighting see the same image as relightRtiFloat.
    const hshref::File ref = hshref::read(path);
    const auto relit = relightRtiFloat(back, c.lights[3]);
    const auto h = hshref::basis(c.lights[3]);
    double worst = 0;
    for (int y = 0; y < 21; ++y)
        for (int x = 0; x < 33; ++x)
            for (int b = 0; b < 3; ++b)
                worst = std::max(worst, std::fabs(hshref::relight(ref, x, y, b, h) - relit[(std::size_t(y) * 33 + x) * 3 + b]));
    EXPECT_LT(worst, 1e-5);
    // The evaluator's error of the file against the photos matches the reference's.
    HshEvaluator ev(back, c.lights, orderOptions(3));
    const auto views = c.views();
    for (int i = 0; i < 20; ++i) ev.add(i, views[std::size_t(i)]);
    double sse = 0;
    for (int i = 0; i < 20; ++i) {
        const auto hi = hshref::basis(c.lights[std::size_t(i)]);
        for (int y = 0; y < 21; ++y)
            for (int x = 0; x < 33; ++x)
                for (int b = 0; b < 3; ++b) {
                    const double e = hshref::relight(ref, x, y, b, hi) - c.images[std::size_t(i)][(std::size_t(y) * 33 + x) * 3 + b];
                    sse += e * e;
                }
    }
    EXPECT_NEAR(ev.report().rmse, std::sqrt(sse / (20.0 * 33 * 21 * 3)), 1e-6);
    std::filesystem::remove_all(dir);
}

TEST(HshFit, StreamingAndThreadCountGiveIdenticalBytes) {
    const HshCapture c = makeCapture(70, 45, 14, 9, 0.02, 3);
    const auto views = c.views();
    HshFitOptions one = orderOptions(3), two = orderOptions(3);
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

TEST(HshFit, TrimmingRemovesHighlights) {
    HshCapture c = makeCapture(24, 16, 16, 9, 0.0, 4);
    // One saturated highlight per pixel, in a different photo for each pixel.
    for (std::size_t p = 0; p < 24 * 16; ++p)
        for (int b = 0; b < 3; ++b) c.images[p % 16][p * 3 + b] = 3.0f;
    HshFitOptions plain = orderOptions(3), trimmed = orderOptions(3);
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
    const auto lights = fittest::spreadLights(12);
    std::vector<std::vector<std::uint8_t>> photos(12, std::vector<std::uint8_t>(16 * 8, 0));
    for (int i = 0; i < 12; ++i) photos[std::size_t(i)][5] = std::uint8_t(10 * i);
    std::vector<ImageView> views;
    for (const auto& p : photos) views.push_back(ImageView::packed(p.data(), 16, 8, 1, SampleType::U8));
    const HshFit fit = fitHsh(views, lights, orderOptions(3));
    for (float v : fit.rti.coeffs) ASSERT_TRUE(std::isfinite(v));
    EXPECT_EQ(fit.rti.at(0, 0, 5, 0), fit.rti.at(2, 0, 5, 0));  // gray: the same in every band
    EXPECT_NO_THROW(encodeRti(fit.rti));
}

TEST(HshFit, BadInputIsRejectedClearly) {
    const auto lights = fittest::spreadLights(12);
    EXPECT_THROW(HshFitter(8, 8, lights, orderOptions(4)), Error);
    EXPECT_THROW(HshFitter(8, 8, lights, orderOptions(1)), Error);
    EXPECT_THROW(HshFitter(0, 8, lights, orderOptions(3)), Error);
    HshFitOptions trim = orderOptions(3);
    trim.trimDark = 2, trim.trimBright = 2;  // 8 left for 9 terms
    EXPECT_THROW(HshFitter(8, 8, lights, trim), Error);
    trim.trimDark = 1, trim.trimBright = 2;
    EXPECT_NO_THROW(HshFitter(8, 8, lights, trim));
    HshFitOptions gains = orderOptions(2);
    gains.gains = {1, 2};
    EXPECT_THROW(HshFitter(8, 8, lights, gains), Error);
    HshFitOptions ridge = orderOptions(2);
    ridge.ridges = {0.1, -1};
    EXPECT_THROW(HshFitter(8, 8, lights, ridge), Error);
    ridge.ridges = {NAN};
    EXPECT_THROW(HshFitter(8, 8, lights, ridge), Error);

    std::vector<float> px(8 * 8 * 3, 0.5f);
    const ImageView v = ImageView::packed(px.data(), 8, 8, 3, SampleType::F32);
    HshFitter f(8, 8, lights, orderOptions(3));
    EXPECT_THROW(f.add(12, v), Error);
    EXPECT_THROW(f.add(0, v, 1), Error);  // past the bottom
    f.add(0, v);
    EXPECT_THROW(f.add(0, v), Error);  // twice
    EXPECT_THROW(f.finish(), Error);    // images 1..11 missing
    HshFitter t(8, 8, lights, trim);
    EXPECT_THROW(t.add(0, v), Error);  // trimmed: addAll only
    EXPECT_THROW(fitHsh(std::vector<ImageView>(3, v), lights, orderOptions(3)), Error);
}

TEST(HshWrite, MalformedImagesAreRejectedAndLeaveNoFile) {
    Rti r;
    r.width = 2, r.height = 2, r.bands = 3, r.terms = 9;
    r.coeffs.assign(2 * 2 * 3 * 9, 0.25f);
    EXPECT_NO_THROW(encodeRti(r));
    Rti bad = r;
    bad.terms = 6;
    EXPECT_THROW(encodeRti(bad), Error);
    bad = r, bad.bands = 1;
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

    const auto dir = test::tempDir("hsh-write-bad");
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

TEST(HshNormals, LambertianSurfacesGiveTheirNormals) {
    // A Lambertian relief (normals tilted up to 25°) under 30 lights, fitted, then rtiNormals.
    const int w = 24, h = 16;
    const auto lights = fittest::spreadLights(30);
    std::vector<Vec3> truth;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const double tilt = 25.0 * M_PI / 180 * (x + 0.5) / w, az = 2 * M_PI * (y + 0.5) / h;
            truth.push_back({float(std::sin(tilt) * std::cos(az)), float(std::sin(tilt) * std::sin(az)), float(std::cos(tilt))});
        }
    std::vector<std::vector<float>> images;
    std::vector<ImageView> views;
    for (const auto& l : lights) {
        std::vector<float> im(std::size_t(w) * h * 3);
        for (std::size_t p = 0; p < truth.size(); ++p) {
            const double d = std::max(0.0, double(truth[p].x) * l.x + double(truth[p].y) * l.y + double(truth[p].z) * l.z);
            for (int b = 0; b < 3; ++b) im[p * 3 + b] = float(0.8 * d * (0.6 + 0.2 * b));
        }
        images.push_back(std::move(im));
    }
    for (const auto& im : images) views.push_back(ImageView::packed(im.data(), w, h, 3, SampleType::F32));
    const Rti rti = fitHsh(views, lights, orderOptions(3)).rti;
    const std::vector<float> n = rtiNormals(rti);
    double worst = 0;
    for (std::size_t p = 0; p < truth.size(); ++p) {
        const double dot = n[3 * p] * truth[p].x + n[3 * p + 1] * truth[p].y + n[3 * p + 2] * truth[p].z;
        worst = std::max(worst, std::acos(std::min(1.0, dot)) * 180 / M_PI);
    }
    EXPECT_LT(worst, 3.0);
    // Black pixels face the camera; a malformed image is refused.
    Rti black = rti;
    std::fill(black.coeffs.begin(), black.coeffs.end(), 0.0f);
    EXPECT_EQ(rtiNormals(black)[2], 1.0f);
    black.coeffs.pop_back();
    EXPECT_THROW(rtiNormals(black), Error);
}
