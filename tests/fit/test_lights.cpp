// SPDX-License-Identifier: Apache-2.0
// .lp reading/writing quirks and the chrome-sphere geometry on synthetic pictures.
#include <gtest/gtest.h>

#include <random>

#include <cmath>
#include <fstream>

#include "ptm/error.hpp"
#include "ptm/lights.hpp"
#include "ptm_test/test_data.hpp"
#include "ptm_test/temp_dir.hpp"

using namespace ptm;

namespace {
void writeText(const std::filesystem::path& p, const std::string& s) { std::ofstream(p, std::ios::binary) << s; }

std::string errorOf(const std::function<void()>& fn) {
    try {
        fn();
    } catch (const Error& e) {
        return e.what();
    }
    return "";
}
}  // namespace

TEST(Lp, ParsesNamesWithSpacesDecimalCommasAndCrlf) {
    const auto e = parseLp(
        "\xEF\xBB\xBF"
        "3\r\nmy photo 1.jpg 0,5 0,5 0,7071\r\n\r\nb.png\t0 0 2\n  c d.tif -0.5 0.0 0.8660  \n",
        "x.lp");
    ASSERT_EQ(e.size(), 3u);
    EXPECT_EQ(e[0].name, "my photo 1.jpg");
    EXPECT_NEAR(e[0].direction.x, 0.5, 1e-4);
    EXPECT_NEAR(e[1].direction.z, 1.0, 1e-6);  // normalised
    EXPECT_EQ(e[2].name, "c d.tif");
}

TEST(Lp, ErrorsNameTheLineAndProblem) {
    EXPECT_NE(errorOf([] { parseLp("3\na 0 0 1\nb 0 0 1\n", "x.lp"); }).find("declares 3 lights but has 2"),
              std::string::npos);
    EXPECT_NE(errorOf([] { parseLp("1\na 0 zz 1\n", "x.lp"); }).find("line 2: 'zz' is not a number"),
              std::string::npos);
    EXPECT_NE(errorOf([] { parseLp("1\n0 0 1\n", "x.lp"); }).find("line 2"), std::string::npos);
    EXPECT_NE(errorOf([] { parseLp("two\n", "x.lp"); }).find("not a light count"), std::string::npos);
    EXPECT_NE(errorOf([] { parseLp("1\na 0 0 0\n", "x.lp"); }).find("zero"), std::string::npos);
    EXPECT_NE(errorOf([] { parseLp("", "x.lp"); }).find("x.lp"), std::string::npos);
}

TEST(Lp, ResolvesRelativeAndWindowsPathsAndReportsMissingFiles) {
    const ::ptm::test::TempDir dir("fit_lp");
    std::filesystem::create_directories(dir / "sub");
    writeText(dir / "sub" / "a b.jpg", "x");
    writeText(dir / "IMG_2.JPG", "x");
    writeText(dir / "l.lp", "2\nsub/a b.jpg 0 0 1\nC:\\shoot\\jpeg-exports\\IMG_2.JPG 0.1 0.2 0.9\n");
    const auto e = readLp((dir / "l.lp").string());
    EXPECT_EQ(std::filesystem::path(e[0].path), dir / "sub" / "a b.jpg");
    EXPECT_EQ(std::filesystem::path(e[1].path), dir / "IMG_2.JPG");
    writeText(dir / "m.lp", "1\nmissing.jpg 0 0 1\n");
    EXPECT_NE(errorOf([&] { readLp((dir / "m.lp").string()); }).find("'missing.jpg' not found"), std::string::npos);
    EXPECT_NO_THROW(readLp((dir / "m.lp").string(), false));
    // Round trip through writeLp.
    writeLp((dir / "w.lp").string(), e);
    const auto back = readLp((dir / "w.lp").string(), false);
    ASSERT_EQ(back.size(), 2u);
    EXPECT_EQ(back[0].name, "sub/a b.jpg");
    EXPECT_NEAR(back[1].direction.y, e[1].direction.y, 1e-6);
    std::vector<LightEntry> bad = {{"a\nb", "", {0, 0, 1}}};
    EXPECT_THROW(formatLp(bad), Error);
}

namespace {
// A chrome sphere picture: dark sphere with a small bright highlight where the mirror reflects `l`.
std::vector<std::uint8_t> spherePhoto(int w, int h, const Circle& c, Vec3 l) {
    // Orthographic: the normal is the half-vector of l and the viewer +z.
    const Vec3 n = normalized({l.x, l.y, l.z + 1});
    const double hx = c.x + n.x * c.r, hy = c.y - n.y * c.r;
    std::vector<std::uint8_t> im(std::size_t(w) * h * 3, 10);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const double d = std::hypot(x + 0.5 - hx, y + 0.5 - hy);
            if (std::hypot(x + 0.5 - c.x, y + 0.5 - c.y) < c.r)
                for (int k = 0; k < 3; ++k)
                    im[(std::size_t(y) * w + x) * 3 + k] = std::uint8_t(40 + 215 * std::exp(-d * d / 4));
        }
    return im;
}
}  // namespace

TEST(Sphere, HighlightsGiveTheLightBack) {
    const Circle c{60.3, 50.7, 40.2};
    std::vector<std::uint8_t> mask(120 * 100 * 3, 0);
    for (int y = 0; y < 100; ++y)
        for (int x = 0; x < 120; ++x)
            if (std::hypot(x + 0.5 - c.x, y + 0.5 - c.y) < c.r) mask[(std::size_t(y) * 120 + x) * 3] = 255;
    const Circle m = circleFromMask(ImageView::packed(mask.data(), 120, 100, 3, SampleType::U8));
    EXPECT_NEAR(m.x, c.x, 0.1);
    EXPECT_NEAR(m.y, c.y, 0.1);
    EXPECT_NEAR(m.r, c.r, 0.2);
    for (Vec3 l : {Vec3{0.5f, 0.4f, 0.768f}, Vec3{-0.3f, 0.6f, 0.742f}, Vec3{0, 0, 1}}) {
        l = normalized(l);
        const auto im = spherePhoto(120, 100, c, l);
        const Highlight h = findHighlight(ImageView::packed(im.data(), 120, 100, 3, SampleType::U8), c);
        ASSERT_TRUE(h.found) << h.reason;
        const double dot = h.light.x * l.x + h.light.y * l.y + h.light.z * l.z;
        EXPECT_LT(std::acos(std::min(1.0, dot)) * 180 / M_PI, 1.0);
    }
    // No highlight: rejected with a reason.
    std::vector<std::uint8_t> flat(120 * 100 * 3, 60);
    const Highlight none = findHighlight(ImageView::packed(flat.data(), 120, 100, 3, SampleType::U8), c);
    EXPECT_FALSE(none.found);
    EXPECT_NE(none.reason.find("no highlight"), std::string::npos);
    // The diagnostic picture marks the circle in green.
    const auto im = spherePhoto(120, 100, c, {0, 0, 1});
    const std::vector<ImageView> photos = {ImageView::packed(im.data(), 120, 100, 3, SampleType::U8)};
    const std::vector<Highlight> hs = {findHighlight(photos[0], c)};
    const Image8 d = sphereDiagnostic(photos, c, hs);
    const int gx = int(c.x + c.r), gy = int(c.y);
    EXPECT_EQ(d.pixels[(std::size_t(gy) * 120 + gx) * 3 + 1], 255);
}

namespace {
// Photos of a sphere whose rim is only a few levels above the black background (as on real
// captures), a bright highlight per photo, a small bright disc elsewhere (a distractor), noise.
std::vector<std::vector<std::uint8_t>> dimRimPhotos(int w, int h, const Circle& c, double scale) {
    std::mt19937 rng(3);
    std::normal_distribution<double> noise(0.0, 0.6);
    std::vector<std::vector<std::uint8_t>> photos;
    for (Vec3 l : {Vec3{0.5f, 0.4f, 0.768f}, Vec3{-0.3f, 0.6f, 0.742f}, Vec3{0, 0, 1}, Vec3{0.2f, -0.5f, 0.84f},
                   Vec3{-0.6f, -0.2f, 0.77f}, Vec3{0.1f, 0.7f, 0.7f}}) {
        auto im = spherePhoto(w, h, c, normalized(l));
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) {
                const double d = std::hypot(x + 0.5 - c.x, y + 0.5 - c.y);
                double v = d < c.r ? im[(std::size_t(y) * w + x) * 3] - 37.0 : 0.0;               // dark sphere body
                if (d < c.r && d > c.r - 4 * scale) v += 3;                                       // the rim
                if (std::hypot(x + 0.5 - 25 * scale, y + 0.5 - 30 * scale) < 9 * scale) v = 200;  // distractor
                v = std::clamp(v + noise(rng), 0.0, 255.0);
                for (int k = 0; k < 3; ++k) im[(std::size_t(y) * w + x) * 3 + k] = std::uint8_t(v + 0.5);
            }
        photos.push_back(std::move(im));
    }
    return photos;
}

std::vector<ImageView> viewsOf(const std::vector<std::vector<std::uint8_t>>& photos, int w, int h) {
    std::vector<ImageView> views;
    for (const auto& p : photos) views.push_back(ImageView::packed(p.data(), w, h, 3, SampleType::U8));
    return views;
}

// Synthetic dim-rim photos of circle c, in which findSphere must find c; returns the photos.
std::vector<std::vector<std::uint8_t>> expectSphereFound(int w, int h, const Circle& c, double scale,
                                                         double centreTolerance, double radiusTolerance) {
    auto photos = dimRimPhotos(w, h, c, scale);
    const Circle found = findSphere(viewsOf(photos, w, h));
    EXPECT_NEAR(found.x, c.x, centreTolerance);
    EXPECT_NEAR(found.y, c.y, centreTolerance);
    EXPECT_NEAR(found.r, c.r, radiusTolerance);
    return photos;
}
}  // namespace

TEST(Sphere, FoundWithoutAMaskFromADimRimAmongHighlightsAndNoise) {
    const int w = 200, h = 150;
    const Circle c{112.4, 71.8, 46.3};
    const auto photos = expectSphereFound(w, h, c, 1.0, 1.0, 1.5);
    const std::vector<ImageView> views = viewsOf(photos, w, h);
    // The same inside a region (coordinates stay the photo's).
    SphereSearch in;
    in.region = {50, 10, 130, 125};
    const Circle regional = findSphere(views, in);
    EXPECT_NEAR(regional.x, c.x, 1.0);
    EXPECT_NEAR(regional.y, c.y, 1.0);

    // Nothing round: a clear error, as for a region outside the photos or an empty radius range.
    std::vector<std::uint8_t> black(std::size_t(w) * h * 3, 0);
    const std::vector<ImageView> blank(4, ImageView::packed(black.data(), w, h, 3, SampleType::U8));
    EXPECT_THROW(findSphere(blank), Error);
    SphereSearch outside;
    outside.region = {150, 100, 100, 100};
    EXPECT_THROW(findSphere(views, outside), Error);
    SphereSearch empty;
    empty.minRadius = 60, empty.maxRadius = 50;
    EXPECT_THROW(findSphere(views, empty), Error);
    EXPECT_THROW(findSphere({}), Error);
}

TEST(Sphere, LargePhotosAreSearchedAtAReducedScaleAndRefinedAtFullResolution) {
    // 1.2 MP: searched at half scale (at most about a megapixel), refined on the full photos.
    const int w = 1280, h = 960;
    const Circle c{719.4, 459.5, 296.3};
    expectSphereFound(w, h, c, 6.0, 1.5, 2.5);
}

TEST(Sphere, PerspectiveTendsToOrthographicAndCorrectsOffAxisSpheres) {
    const Circle c{300, 200, 50};
    const Vec3 ortho = reflectedLight(c, 320, 180, {});
    SphereParams far;
    far.focalLength = 1e6;
    const Vec3 p = reflectedLight(c, 320, 180, far, 600, 400);
    EXPECT_NEAR(p.x, ortho.x, 1e-3);
    EXPECT_NEAR(p.y, ortho.y, 1e-3);
    // A sphere off the axis seen by a wide lens: the highlight at its centre is not (0,0,1) but
    // the direction back along the viewing ray, toward the camera: (−200, 0, 500) normalised.
    SphereParams wide;
    wide.focalLength = 500;
    const Circle side{500, 200, 50};
    const Vec3 q = reflectedLight(side, 500, 200, wide, 600, 400);
    EXPECT_NEAR(q.x, -200 / std::sqrt(200.0 * 200 + 500 * 500), 1e-3);
    EXPECT_NEAR(q.y, 0.0, 1e-3);
    const Vec3 o = reflectedLight(side, 500, 200, {});
    EXPECT_NEAR(o.z, 1.0, 1e-6);
}
