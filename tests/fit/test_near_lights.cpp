// SPDX-License-Identifier: Apache-2.0
// Near lights: the fit with each pixel's own light direction and (d/d₀)² correction against a
// per-pixel least-squares reference, distant lamps against the directional fit, the rendered
// dome capture's targets, thread independence and bad input.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cstdlib>
#include <cmath>
#include <vector>

#include "fit/near_lights.hpp"
#include "near_capture.hpp"
#include "ptm/error.hpp"
#include "ptm/fit.hpp"
#include "ptm/lights.hpp"
#include "ptm/relight.hpp"

using namespace ptm;

namespace {

FitParams nearParams(const ::ptm::test::NearCapture& c, PtmFormat kind) {
    FitParams o;
    o.kind = kind;
    o.nearLights = c.lamps;
    return o;
}

double angleDeg(const Vec3& a, const Vec3& b) {
    const double d = std::clamp(double(a.x) * b.x + double(a.y) * b.y + double(a.z) * b.z, -1.0, 1.0);
    return std::acos(d) * 180 / M_PI;
}

double medianNormalError(const Ptm& p, const ::ptm::test::NearCapture& c) {
    const auto n = computeNormals(p);
    std::vector<double> err;
    for (std::size_t q = 0; q < c.normals.size(); ++q)
        err.push_back(angleDeg({n[3 * q], n[3 * q + 1], n[3 * q + 2]}, c.normals[q]));
    std::nth_element(err.begin(), err.begin() + std::ptrdiff_t(err.size() / 2), err.end());
    return err[err.size() / 2];
}

// Relit from (0,0,1) against the truth (albedo · n_z · exposure): the RMSE in 8-bit levels and
// the brightness of the outer ring (beyond 0.4 widths from the centre) relative to the centre
// (within 0.1 widths), each as the mean of relit / truth.
struct Overhead {
    double rmse, ringOverCentre;
};
Overhead overhead(const Ptm& p, const ::ptm::test::NearCapture& c, double exposure = 0.62) {
    const auto img = relightFloat(p, {0, 0, 1});
    double se = 0, ring = 0, centre = 0;
    int ringN = 0, centreN = 0;
    for (int y = 0; y < c.height; ++y)
        for (int x = 0; x < c.width; ++x) {
            const std::size_t q = std::size_t(y) * c.width + x;
            const double r = std::hypot(x + 0.5 - 0.5 * c.width, y + 0.5 - 0.5 * c.height) / c.width;
            double got = 0, want = 0;
            for (int ch = 0; ch < 3; ++ch) {
                const double t = exposure * c.albedo[q * 3 + ch] * c.normals[q].z;
                const double g = std::clamp(double(img[q * 3 + ch]), 0.0, 1.0);
                se += (g - t) * (g - t) * 255 * 255;
                got += g, want += t;
            }
            if (r > 0.4) ring += got / want, ++ringN;
            if (r < 0.1) centre += got / want, ++centreN;
        }
    return {std::sqrt(se / (3.0 * c.normals.size())), (ring / ringN) / (centre / centreN)};
}

// The per-pixel least-squares fit with the exact directions and corrections (Eigen, double).
std::vector<double> referenceRgb(const ::ptm::test::NearCapture& c, int x, int y) {
    const detail::NearGeometry g(c.lamps, c.width, c.height);
    const int n = g.lightCount();
    Eigen::MatrixXd a(n, 6), b(n, 3);
    for (int i = 0; i < n; ++i) {
        Vec3 l;
        double corr;
        g.light(i, x + 0.5, y + 0.5, l, corr);
        a.row(i) << double(l.x) * l.x, double(l.y) * l.y, double(l.x) * l.y, l.x, l.y, 1;
        for (int ch = 0; ch < 3; ++ch)
            b(i, ch) = c.photos[std::size_t(i)][(std::size_t(y) * c.width + x) * 3 + ch] / 255.0 * corr;
    }
    const Eigen::MatrixXd f = (a.transpose() * a).ldlt().solve(a.transpose() * b);
    std::vector<double> out;
    for (int ch = 0; ch < 3; ++ch)
        for (int k = 0; k < 6; ++k) out.push_back(f(k, ch));
    return out;
}

TEST(NearLights, RgbFitIsThePerPixelLeastSquaresFit) {
    // 200 px: stretches of 16 px at this lamp distance (the coarsest interpolation the fitter does
    // relative to the image), 45 lamps at 1.5 image widths.
    const auto c = ::ptm::test::renderNearCapture(200, 120, ::ptm::test::spreadLights(45), 1.5);
    const Ptm p = fitPtm(c.views(), c.centreDirections, nearParams(c, PtmFormat::Rgb));
    double worst = 0;
    for (int y = 0; y < c.height; y += 7)
        for (int x = 0; x < c.width; ++x) {
            const auto ref = referenceRgb(c, x, y);
            for (int ch = 0; ch < 3; ++ch)
                for (int k = 0; k < 6; ++k)
                    worst = std::max(worst, std::abs(ref[std::size_t(ch * 6 + k)] - p.at(rgbCoeffPlane(ch, k), x, y)));
        }
    // Coefficients are of order 1; 1e-3 is a quarter of an 8-bit level.
    EXPECT_LT(worst, 1e-3);
}

TEST(NearLights, DistantLampsGiveTheDirectionalFit) {
    const auto c = ::ptm::test::renderNearCapture(96, 64, ::ptm::test::spreadLights(30), 1.5);
    ::ptm::test::NearCapture far = c;
    for (auto& pos : far.lamps.positions) pos = {pos.x * 1e4f, pos.y * 1e4f, pos.z * 1e4f};
    for (PtmFormat kind : {PtmFormat::Rgb, PtmFormat::Lrgb}) {
        FitParams distant;
        distant.kind = kind;
        const Ptm d = fitPtm(c.views(), c.centreDirections, distant);
        const Ptm n = fitPtm(c.views(), c.centreDirections, nearParams(far, kind));
        double worst = 0;
        for (std::size_t q = 0; q < d.data().size(); ++q)
            worst = std::max(worst, double(std::abs(d.data()[q] - n.data()[q])));
        EXPECT_LT(worst, 2e-4) << (kind == PtmFormat::Rgb ? "RGB" : "LRGB");
    }
}

TEST(NearLights, ResultsDoNotDependOnThreadsOrBands) {
    const auto c = ::ptm::test::renderNearCapture(150, 70, ::ptm::test::spreadLights(20), 1.2);
    FitParams one = nearParams(c, PtmFormat::Lrgb), two = one;
    one.exec.threads = 1, two.exec.threads = 2;
    const Ptm a = fitPtm(c.views(), c.centreDirections, one);
    Fitter f(c.width, c.height, c.centreDirections, two);
    for (int y0 = 0; y0 < c.height; y0 += 16) {
        std::vector<ImageView> band;
        for (const auto& v : c.views()) band.push_back(v.rows(y0, std::min(16, c.height - y0)));
        f.addAll(band, y0);
    }
    const Ptm b = f.finish();
    ASSERT_EQ(a.data().size(), b.data().size());
    EXPECT_TRUE(std::equal(a.data().begin(), a.data().end(), b.data().begin()));
}

// A rendered dome capture like the held-out one the targets were set on: 45 lamps on a dome of radius
// 1.5 image widths. Fitted with the directions from the image centre it shows the "spotlight";
// with each pixel's own light it reaches the targets, and with exact positions it is as good as
// the same surface under distant lights.
TEST(NearLights, DomeCaptureTargets) {
    const int w = 192, h = 192;
    const auto dirs = ::ptm::test::spreadLights(45);
    const auto c = ::ptm::test::renderNearCapture(w, h, dirs, 1.5);
    const auto distant = ::ptm::test::renderNearCapture(w, h, dirs, 0);
    FitParams plain;
    plain.kind = PtmFormat::Rgb;
    const Ptm asDirectional = fitPtm(c.views(), c.centreDirections, plain);
    const Ptm nearFit = fitPtm(c.views(), c.centreDirections, nearParams(c, PtmFormat::Rgb));
    const Ptm distantFit = fitPtm(distant.views(), distant.centreDirections, plain);
    const double eDirectional = medianNormalError(asDirectional, c), eNear = medianNormalError(nearFit, c),
                 eDistant = medianNormalError(distantFit, distant);
    const Overhead oDirectional = overhead(asDirectional, c), oNear = overhead(nearFit, c),
                   oDistant = overhead(distantFit, distant);
    std::printf("normals median: directions from the centre %.2f°, near lights %.2f°, distant lights %.2f°\n",
                eDirectional, eNear, eDistant);
    std::printf("relit (0,0,1): ring/centre %.4f / %.4f / %.4f, RMSE %.2f / %.2f / %.2f levels\n",
                oDirectional.ringOverCentre, oNear.ringOverCentre, oDistant.ringOverCentre, oDirectional.rmse,
                oNear.rmse, oDistant.rmse);
    EXPECT_GT(eDirectional, 5.0);  // the problem is there
    EXPECT_LE(eNear, 3.0);
    EXPECT_LE(std::abs(eNear - eDistant), 0.3);
    EXPECT_GE(oNear.ringOverCentre, 0.97);
    EXPECT_LE(oNear.ringOverCentre, 1.03);
    EXPECT_LE(oNear.rmse, 5.0);
    // LRGB reaches them too.
    const Ptm lrgb = fitPtm(c.views(), c.centreDirections, nearParams(c, PtmFormat::Lrgb));
    EXPECT_LE(medianNormalError(lrgb, c), 3.0);
    EXPECT_LE(overhead(lrgb, c).rmse, 5.0);
}

TEST(NearLights, ColourGainsMultiplyTheSamples) {
    const auto c = ::ptm::test::renderNearCapture(64, 48, ::ptm::test::spreadLights(12), 1.5);
    // Photo i tinted by 1/g_i per channel, with gains g_i that undo it.
    ::ptm::test::NearCapture tinted = c;
    std::vector<std::array<float, 3>> gains;
    for (std::size_t i = 0; i < c.photos.size(); ++i) {
        const std::array<float, 3> g = {1.0f + 0.02f * float(i % 5), 1.0f, 1.25f - 0.03f * float(i % 4)};
        for (std::size_t q = 0; q < c.photos[i].size(); ++q)
            tinted.photos[i][q] = std::uint8_t(std::lround(c.photos[i][q] / g[q % 3]));
        gains.push_back(g);
    }
    const Ptm a = fitPtm(c.views(), c.centreDirections, nearParams(c, PtmFormat::Rgb));
    FitParams withGains = nearParams(tinted, PtmFormat::Rgb);
    withGains.colourGains = gains;
    const Ptm b = fitPtm(tinted.views(), c.centreDirections, withGains);
    double worst = 0;
    for (std::size_t q = 0; q < a.data().size(); ++q)
        worst = std::max(worst, double(std::abs(a.data()[q] - b.data()[q])));
    EXPECT_LT(worst, 0.03);  // the rounding of the tinted photos
    EXPECT_GT(worst, 0.0);
    // The same with distant lights, streamed one photo at a time (Fitter::add) and all at once.
    FitParams plain, plainGains;
    plain.kind = plainGains.kind = PtmFormat::Rgb;
    plainGains.colourGains = gains;
    const Ptm d = fitPtm(c.views(), c.centreDirections, plain);
    Fitter one(c.width, c.height, c.centreDirections, plainGains);
    for (int i = 0; i < int(c.photos.size()); ++i) one.add(i, tinted.views()[std::size_t(i)]);
    for (const Ptm& e : {fitPtm(tinted.views(), c.centreDirections, plainGains), one.finish()}) {
        double w2 = 0;
        for (std::size_t q = 0; q < d.data().size(); ++q)
            w2 = std::max(w2, double(std::abs(d.data()[q] - e.data()[q])));
        EXPECT_LT(w2, 0.03);
    }
}

TEST(NearLights, BadInputIsAnErrorNamingTheLight) {
    const auto c = ::ptm::test::renderNearCapture(32, 32, ::ptm::test::spreadLights(10), 1.5);
    auto expectError = [&](NearLights lamps, const std::string& part) {
        FitParams o;
        o.nearLights = lamps;
        try {
            Fitter f(32, 32, c.centreDirections, o);
            FAIL() << "accepted: " << part;
        } catch (const Error& e) {
            EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
        }
    };
    NearLights below = c.lamps;
    below.positions[3].z = 0;
    expectError(below, "light 3");
    NearLights noWidth = c.lamps;
    noWidth.imageWidth = 0;
    expectError(noWidth, "image width");
    NearLights fewer = c.lamps;
    fewer.positions.pop_back();
    expectError(fewer, "9 lamp positions for 10");
    {
        FitParams o;
        o.colourGains.assign(10, {1, 1, 1});
        o.colourGains[7][1] = -1;
        try {
            Fitter f(32, 32, c.centreDirections, o);
            FAIL() << "accepted a negative colour gain";
        } catch (const Error& e) {
            EXPECT_NE(std::string(e.what()).find("light 7"), std::string::npos) << e.what();
        }
    }
    // A lamp right above the image: seen from everywhere in it the set stays usable.
    NearLights trimmed = c.lamps;
    FitParams o;
    o.nearLights = trimmed;
    o.trimDark = 1;
    EXPECT_THROW(Fitter(32, 32, c.centreDirections, o), Error);
    o.trimDark = 0;
    Fitter f(32, 32, c.centreDirections, o);
    EXPECT_THROW(f.add(0, c.views()[0]), Error);
}

}  // namespace

namespace {

// A mirror sphere resting on the object plane, photographed from above (orthographic), under a
// point lamp: the highlight is where the sphere's normal halves the view and the direction to
// the lamp from that point (found by fixed-point iteration), drawn as a small Gaussian on a
// dim disc. Lengths in image widths.
void drawChromeSphere(std::vector<std::uint8_t>& im, int w, int h, const Circle& s, const Vec3& lamp) {
    const double px = 1.0 / w, rho = s.r * px;
    const double c[3] = {(s.x - 0.5 * w) * px, (0.5 * h - s.y) * px, rho};
    double n[3] = {0, 0, 1};
    for (int it = 0; it < 50; ++it) {
        double l[3], len = 0;
        for (int k = 0; k < 3; ++k) l[k] = double((&lamp.x)[k]) - (c[k] + rho * n[k]), len += l[k] * l[k];
        len = std::sqrt(len);
        double m[3] = {l[0] / len, l[1] / len, l[2] / len + 1}, ml = std::sqrt(m[0] * m[0] + m[1] * m[1] + m[2] * m[2]);
        for (int k = 0; k < 3; ++k) n[k] = m[k] / ml;
    }
    const double hx = s.x + s.r * n[0], hy = s.y - s.r * n[1];
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const double dx = x + 0.5 - s.x, dy = y + 0.5 - s.y;
            if (dx * dx + dy * dy > s.r * s.r) continue;
            const double d2 = (x + 0.5 - hx) * (x + 0.5 - hx) + (y + 0.5 - hy) * (y + 0.5 - hy);
            const double v = 40 + 215 * std::exp(-d2 / (2 * 3.0 * 3.0));  // a lamp of some size: a few pixels
            auto& o = im[std::size_t(y) * w + x];
            o = std::uint8_t(std::max<long>(o, std::lround(std::min(255.0, v))));
        }
}

TEST(NearLights, PositionsFromTwoSpheres) {
    const int w = 600, h = 400;
    const Circle a{110, 200, 90}, b{490, 210, 90};
    const auto dirs = ::ptm::test::spreadLights(24);
    const double radius = 1.5;
    std::vector<std::vector<std::uint8_t>> photos;
    std::vector<Vec3> lamps;
    for (const auto& d : dirs) {
        const Vec3 u = normalized(d);
        lamps.push_back({float(u.x * radius), float(u.y * radius), float(u.z * radius)});
        std::vector<std::uint8_t> im(std::size_t(w) * h, 0);
        drawChromeSphere(im, w, h, a, lamps.back());
        drawChromeSphere(im, w, h, b, lamps.back());
        photos.push_back(std::move(im));
    }
    std::vector<SphereHighlights> spheres(2);
    spheres[0].circle = a, spheres[1].circle = b;
    for (const auto& p : photos) {
        const auto v = ImageView::packed(p.data(), w, h, 1, SampleType::U8);
        spheres[0].highlights.push_back(findHighlight(v, a));
        spheres[1].highlights.push_back(findHighlight(v, b));
    }
    const auto found = lampsFromSpheres(spheres, w, h, 1.0);
    double worstDistance = 0, worstAngle = 0;
    for (std::size_t i = 0; i < lamps.size(); ++i) {
        ASSERT_TRUE(found[i].found) << i << ": " << found[i].reason;
        const Vec3 p = found[i].position, t = lamps[i];
        worstDistance = std::max(worstDistance, std::hypot(p.x - t.x, p.y - t.y, p.z - t.z) / radius);
        worstAngle = std::max(worstAngle, angleDeg(normalized(p), normalized(t)));
        if (std::getenv("NEAR_DEBUG"))
            std::printf("%zu: elev %.1f err %.4f miss %.5f\n", i, std::asin(normalized(t).z) * 180 / M_PI,
                        std::hypot(p.x - t.x, p.y - t.y, p.z - t.z) / radius, found[i].missDistance);
    }
    std::printf("positions from two spheres: worst %.3f%% of the dome radius, %.3f°\n", 100 * worstDistance,
                worstAngle);
    EXPECT_LE(worstDistance, 0.01);
    EXPECT_LE(worstAngle, 0.5);
    // Fitting a capture with the positions found is as good as with the exact ones.
    const auto c = ::ptm::test::renderNearCapture(128, 96, dirs, radius);
    ::ptm::test::NearCapture estimated = c;
    for (std::size_t i = 0; i < lamps.size(); ++i) estimated.lamps.positions[i] = found[i].position;
    const double eExact = medianNormalError(fitPtm(c.views(), c.centreDirections, nearParams(c, PtmFormat::Rgb)), c);
    const double eFound =
        medianNormalError(fitPtm(c.views(), c.centreDirections, nearParams(estimated, PtmFormat::Rgb)), c);
    EXPECT_LE(std::abs(eFound - eExact), 0.3) << eFound << " vs " << eExact;
    // The diagnostic shows both spheres and the rays.
    std::vector<ImageView> views;
    for (const auto& p : photos) views.push_back(ImageView::packed(p.data(), w, h, 1, SampleType::U8));
    const Image8 d = spheresDiagnostic(views, spheres, found, 1.0);
    int cyan = 0, green = 0;
    for (std::size_t q = 0; q < d.pixels.size(); q += 3) {
        cyan += d.pixels[q] == 0 && d.pixels[q + 1] == 220 && d.pixels[q + 2] == 255;
        green += d.pixels[q] == 0 && d.pixels[q + 1] == 255 && d.pixels[q + 2] == 0;
    }
    EXPECT_GT(cyan, 24 * 2 * 20);
    EXPECT_GT(green, 2 * 400);
}

TEST(NearLights, RaysThatDoNotMeetAreReportedPerLight) {
    const int w = 600, h = 400;
    const Circle a{110, 200, 90}, b{490, 210, 90};
    const auto dirs = ::ptm::test::spreadLights(8);
    std::vector<SphereHighlights> spheres(2);
    spheres[0].circle = a, spheres[1].circle = b;
    for (std::size_t i = 0; i < dirs.size(); ++i) {
        // Sphere b sees light i's lamp, sphere a light i+1's: the rays belong to different lamps.
        const Vec3 u = normalized(dirs[i]), v = normalized(dirs[(i + 1) % dirs.size()]);
        std::vector<std::uint8_t> im(std::size_t(w) * h, 0);
        drawChromeSphere(im, w, h, a, {v.x * 1.5f, v.y * 1.5f, v.z * 1.5f});
        drawChromeSphere(im, w, h, b, {u.x * 1.5f, u.y * 1.5f, u.z * 1.5f});
        const auto view = ImageView::packed(im.data(), w, h, 1, SampleType::U8);
        spheres[0].highlights.push_back(findHighlight(view, a));
        spheres[1].highlights.push_back(findHighlight(view, b));
    }
    const auto found = lampsFromSpheres(spheres, w, h, 1.0);
    int misses = 0;
    for (const auto& l : found) {
        if (l.found) continue;
        ++misses;
        EXPECT_TRUE(l.reason.find("do not meet") != std::string::npos || l.reason.find("behind") != std::string::npos ||
                    l.reason.find("parallel") != std::string::npos)
            << l.reason;
    }
    EXPECT_GE(misses, 6);
    spheres[1].highlights[2].found = false;
    EXPECT_NE(lampsFromSpheres(spheres, w, h, 1.0)[2].reason.find("found on 1 sphere"), std::string::npos);
    EXPECT_THROW(lampsFromSpheres(std::span(spheres).first(1), w, h, 1.0), Error);
}

}  // namespace
