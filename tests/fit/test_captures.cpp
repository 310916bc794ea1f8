// SPDX-License-Identifier: Apache-2.0
// Real captures (../shared/data/captures): chrome-sphere lights, checked against a textbook
// calibration written independently here and against the matte grey sphere photographed under the
// same lights, and fits of the objects against the least-squares
// optimum. Photos are PNG, decoded with ptmkit::photo_io (capture_data.hpp).
#include <gtest/gtest.h>

#ifdef PTMKIT_TEST_HAVE_PHOTO_IO

#include <Eigen/Dense>
#include <chrono>
#include <cmath>
#include <cstdio>

#include "fit/fit_detail.hpp"
#include "ptm/error.hpp"
#include "ptm/fit.hpp"
#include "ptm/format.hpp"
#include "ptm/lights.hpp"
#include "ptm/relight.hpp"
#include "capture_data.hpp"
#include "ptm_test/test_data.hpp"

using namespace ptm;
using namespace ::ptm::test;

namespace {

double angleDeg(Vec3 a, Vec3 b) {
    return std::acos(std::clamp(double(a.x) * b.x + double(a.y) * b.y + double(a.z) * b.z, -1.0, 1.0)) * 180 / M_PI;
}

// The textbook chrome-sphere calibration, deliberately sharing no code with the library: the
// circle from the mask's bounding box, the highlight as the brightness-weighted centroid of the
// sphere's pixels within 10% of the brightest one, and the mirror reflection written out.
std::vector<Vec3> textbookChromeLights(const std::string& root) {
    const Photo mask = readPng(root + "/chrome/chrome.mask.png");
    int x0 = mask.w, x1 = -1, y0 = mask.h, y1 = -1;
    for (int y = 0; y < mask.h; ++y)
        for (int x = 0; x < mask.w; ++x)
            if (mask.rgb[(std::size_t(y) * mask.w + x) * 3] >= 128)
                x0 = std::min(x0, x), x1 = std::max(x1, x), y0 = std::min(y0, y), y1 = std::max(y1, y);
    if (x1 < 0) throw Error("chrome mask is empty");
    const double cx = (x0 + x1) / 2.0 + 0.5, cy = (y0 + y1) / 2.0 + 0.5, r = (x1 - x0 + 1 + y1 - y0 + 1) / 4.0;
    std::vector<Vec3> out;
    for (const auto& p : readSet(root + "/chrome", "chrome")) {
        const auto brightness = [&](int x, int y) {
            const auto* px = &p.rgb[(std::size_t(y) * p.w + x) * 3];
            return (px[0] + px[1] + px[2]) / 3.0;
        };
        const auto onSphere = [&](int x, int y) { return std::hypot(x + 0.5 - cx, y + 0.5 - cy) < r; };
        double peak = 0;
        for (int y = 0; y < p.h; ++y)
            for (int x = 0; x < p.w; ++x)
                if (onSphere(x, y)) peak = std::max(peak, brightness(x, y));
        double sw = 0, sx = 0, sy = 0;
        for (int y = 0; y < p.h; ++y)
            for (int x = 0; x < p.w; ++x)
                if (const double v = brightness(x, y); onSphere(x, y) && v >= 0.9 * peak)
                    sw += v, sx += v * (x + 0.5), sy += v * (y + 0.5);
        const double nx = (sx / sw - cx) / r, ny = -(sy / sw - cy) / r, nz = std::sqrt(1 - nx * nx - ny * ny);
        out.push_back({float(2 * nz * nx), float(2 * nz * ny), float(2 * nz * nz - 1)});
    }
    return out;
}

// Light directions from the matte sphere alone: with normals from its mask's circle, the lit
// pixels obey I = n·s (s = albedo·intensity·l), a linear least-squares problem for s.
std::vector<Vec3> lambertianLights(const std::string& root, const std::vector<Vec3>& initial) {
    const auto photos = readSet(root + "/gray", "gray");
    const Circle c = circleFromMask(readPng(root + "/gray/gray.mask.png").view());
    std::vector<Vec3> out;
    for (std::size_t i = 0; i < photos.size(); ++i) {
        Vec3 l = initial[i];
        for (int iter = 0; iter < 3; ++iter) {  // re-select the lit pixels with the new estimate
            double m[3][3] = {}, b[3] = {};
            const auto& p = photos[i];
            for (int y = 0; y < p.h; ++y)
                for (int x = 0; x < p.w; ++x) {
                    const double nx = (x + 0.5 - c.x) / c.r, ny = -(y + 0.5 - c.y) / c.r, r2 = nx * nx + ny * ny;
                    if (r2 > 0.9 * 0.9) continue;
                    const double n[3] = {nx, ny, std::sqrt(1 - r2)};
                    if (n[0] * l.x + n[1] * l.y + n[2] * l.z < 0.25) continue;  // away from the terminator
                    const auto* px = &p.rgb[(std::size_t(y) * p.w + x) * 3];
                    // The captures are linear (decoding them as sRGB moves the estimates ~12°).
                    const double v = (px[0] + px[1] + px[2]) / (3.0 * 255);
                    if (v > 0.98) continue;  // saturated
                    for (int r = 0; r < 3; ++r) {
                        b[r] += n[r] * v;
                        for (int k = 0; k < 3; ++k) m[r][k] += n[r] * n[k];
                    }
                }
            double s[3];
            if (!detail::solve3(m, b, s, 0.0))
                throw Error("matte sphere: singular system for light " + std::to_string(i));
            l = normalized({float(s[0]), float(s[1]), float(s[2])});
        }
        out.push_back(l);
    }
    return out;
}

}  // namespace

TEST(Captures, ChromeSphereLightsArePlausibleAndAgreeWithTheMatteSphere) {
    PTMKIT_REQUIRE_DATA(root, "captures");
    const auto chrome = chromeLights(root);
    double maxPair = 0;
    for (std::size_t i = 0; i < 12; ++i) {
        ASSERT_TRUE(chrome.highlights[i].found) << "image " << i << ": " << chrome.highlights[i].reason;
        const Vec3 l = chrome.lights[i];
        EXPECT_NEAR(std::sqrt(l.x * l.x + l.y * l.y + l.z * l.z), 1.0, 1e-5);
        const double elev = std::asin(double(l.z)) * 180 / M_PI;
        EXPECT_GT(elev, 45.0) << i;
        EXPECT_LT(elev, 84.0) << i;
        for (std::size_t j = 0; j < i; ++j) maxPair = std::max(maxPair, angleDeg(l, chrome.lights[j]));
    }
    EXPECT_GT(maxPair, 30.0);  // a spread, not one cluster
    EXPECT_NO_THROW(checkLights(chrome.lights));
    const auto lambert = lambertianLights(root, chrome.lights);
    double worst = 0, sum = 0;
    for (std::size_t i = 0; i < 12; ++i) {
        const double a = angleDeg(chrome.lights[i], lambert[i]);
        worst = std::max(worst, a), sum += a;
        std::printf("light %2zu chrome (%.3f %.3f %.3f) matte (%.3f %.3f %.3f) %.2f deg\n", i,
                    double(chrome.lights[i].x), double(chrome.lights[i].y), double(chrome.lights[i].z),
                    double(lambert[i].x), double(lambert[i].y), double(lambert[i].z), a);
    }
    std::printf("chrome vs matte sphere: mean %.2f deg, worst %.2f deg\n", sum / 12, worst);
    // Measured: mean 2.04°, worst 5.7° (light 2, nearly overhead, where the matte estimate is
    // least constrained). Bounds a little above, so a regression in either method shows.
    EXPECT_LT(sum / 12, 2.2);
    EXPECT_LT(worst, 6.0);
}

TEST(Captures, ChromeSphereLightsAgreeWithATextbookCalibration) {
    PTMKIT_REQUIRE_DATA(root, "captures");
    const auto chrome = chromeLights(root);
    const auto textbook = textbookChromeLights(root);
    double worst = 0, sum = 0;
    for (std::size_t i = 0; i < 12; ++i) {
        const double a = angleDeg(chrome.lights[i], textbook[i]);
        worst = std::max(worst, a), sum += a;
    }
    std::printf("chrome lights vs the textbook calibration: mean %.2f deg, worst %.2f deg\n", sum / 12, worst);
    // Measured: mean 0.33°, worst 0.43° (mostly the bounding box's half-pixel centre).
    EXPECT_LT(sum / 12, 0.6);
    EXPECT_LT(worst, 1.0);
}

TEST(Captures, SphereFoundWithoutTheMaskMatchesTheMask) {
    PTMKIT_REQUIRE_DATA(root, "captures");
    for (const std::string name : {"chrome", "gray"}) {
        const auto photos = readSet(root + "/" + name, name);
        std::vector<ImageView> views;
        for (const auto& p : photos) views.push_back(p.view());
        const Circle mask = circleFromMask(readPng(root + "/" + name + "/" + name + ".mask.png").view());
        const Circle found = findSphere(views);
        std::printf("%s: mask circle (%.2f, %.2f) r %.2f, found (%.2f, %.2f) r %.2f\n", name.c_str(), mask.x, mask.y,
                    mask.r, found.x, found.y, found.r);
        EXPECT_NEAR(found.x, mask.x, 2.0) << name;
        EXPECT_NEAR(found.y, mask.y, 2.0) << name;
        EXPECT_NEAR(found.r, mask.r, 2.0) << name;
        if (name != "chrome") continue;
        // What matters downstream: the lights from either circle.
        double worst = 0;
        for (const auto& p : photos) {
            const Highlight a = findHighlight(p.view(), mask), b = findHighlight(p.view(), found);
            ASSERT_TRUE(a.found && b.found);
            worst = std::max(worst, angleDeg(a.light, b.light));
        }
        std::printf("chrome lights, found circle vs mask circle: worst %.2f deg\n", worst);
        EXPECT_LT(worst, 1.5);
    }
}

TEST(Captures, ObjectFitsReachTheLeastSquaresOptimum) {
    PTMKIT_REQUIRE_DATA(root, "captures");
    const auto lights = chromeLights(root).lights;
    const auto design = detail::makeDesign(checkLights(lights));
    for (const char* name : {"rock", "gray", "buddha"}) {
        const auto photos = readSet(root + "/" + name, name);
        std::vector<ImageView> views;
        for (const auto& p : photos) views.push_back(p.view());
        FitParams o;
        o.kind = PtmFormat::Rgb;
        const Ptm rgb = fitPtm(views, lights, o);
        const FitReport rr = evaluateFit(rgb, views, lights, o);
        o.kind = PtmFormat::Lrgb;
        const Ptm lrgb = fitPtm(views, lights, o);
        const FitReport lr = evaluateFit(lrgb, views, lights, o);
        // Reference RGB optimum: the residual of the projection, per pixel in double.
        double sse = 0, alsSse = 0, oursSse = 0;
        const std::size_t pixels = std::size_t(photos[0].w) * photos[0].h;
        for (std::size_t q = 0; q < pixels; ++q)
            for (int c = 0; c < 3; ++c) {
                double a[6] = {};
                for (int i = 0; i < 12; ++i)
                    for (int k = 0; k < 6; ++k)
                        a[k] += design.pinv[std::size_t(k) * 12 + i] * photos[std::size_t(i)].rgb[q * 3 + c] / 255.0;
                for (int i = 0; i < 12; ++i) {
                    double pred = 0;
                    for (int k = 0; k < 6; ++k) pred += design.rows[std::size_t(i)][k] * a[k];
                    const double e = photos[std::size_t(i)].rgb[q * 3 + c] / 255.0 - pred;
                    sse += e * e;
                }
            }
        const double optimum = std::sqrt(sse / (pixels * 36.0));
        // LRGB optimum on every 37th pixel by alternating least squares.
        for (std::size_t q = 0; q < pixels; q += 37) {
            double col[3] = {0, 0, 0}, L[12] = {};
            for (int i = 0; i < 12; ++i)
                for (int c = 0; c < 3; ++c) col[c] += photos[std::size_t(i)].rgb[q * 3 + c] / (255.0 * 12);
            for (int it = 0; it < 50; ++it) {
                const double cc = col[0] * col[0] + col[1] * col[1] + col[2] * col[2];
                if (cc == 0) break;
                double a[6] = {}, ll = 0;
                for (int i = 0; i < 12; ++i) {
                    double y = 0;
                    for (int c = 0; c < 3; ++c) y += photos[std::size_t(i)].rgb[q * 3 + c] / 255.0 * col[c] / cc;
                    for (int k = 0; k < 6; ++k) a[k] += design.pinv[std::size_t(k) * 12 + i] * y;
                }
                for (int i = 0; i < 12; ++i) {
                    L[i] = 0;
                    for (int k = 0; k < 6; ++k) L[i] += design.rows[std::size_t(i)][k] * a[k];
                    ll += L[i] * L[i];
                }
                for (int c = 0; c < 3; ++c) {
                    double s = 0;
                    for (int i = 0; i < 12; ++i) s += photos[std::size_t(i)].rgb[q * 3 + c] / 255.0 * L[i];
                    col[c] = ll > 0 ? s / ll : 0;
                }
            }
            for (int i = 0; i < 12; ++i) {
                double lum = 0;
                for (int k = 0; k < 6; ++k) lum += design.rows[std::size_t(i)][k] * lrgb.plane(k)[q];
                for (int c = 0; c < 3; ++c) {
                    const double v = photos[std::size_t(i)].rgb[q * 3 + c] / 255.0;
                    const double e1 = v - col[c] * L[i], e2 = v - lrgb.plane(6 + c)[q] * lum;
                    alsSse += e1 * e1, oursSse += e2 * e2;
                }
            }
        }
        std::printf("%-7s RMSE (8-bit levels): RGB %.3f (optimum %.3f), LRGB %.3f; LRGB sample SSE %.5g vs ALS %.5g\n",
                    name, rr.rmse * 255, optimum * 255, lr.rmse * 255, oursSse, alsSse);
        EXPECT_LE(rr.rmse, optimum * 1.01) << name;
        EXPECT_LE(oursSse, alsSse * 1.03) << name;
        for (float v : lrgb.data()) ASSERT_TRUE(std::isfinite(v));
    }
}

namespace {

// The optimal bilinear LRGB of every pixel, computed independently of the fitter: with A = QR
// (Eigen's Householder QR of the 12×6 design), the best rank-1 a·cᵀ of Σ|I_i − c·(A_i·a)|² is
// R⁻¹ times the top singular pair of QᵀI. `meanUnit` splits it with mean L = 1 over the lights
// (C = the mean colour), otherwise with C's largest component 1.
Ptm referenceLrgb(const std::vector<Photo>& photos, const std::vector<Vec3>& lights, bool meanUnit) {
    const int n = int(photos.size()), w = photos[0].w, h = photos[0].h;
    Eigen::MatrixXd A(n, 6);
    for (int i = 0; i < n; ++i) {
        const Vec3 l = normalized(lights[std::size_t(i)]);
        A.row(i) << double(l.x) * l.x, double(l.y) * l.y, double(l.x) * l.y, l.x, l.y, 1.0;
    }
    const Eigen::HouseholderQR<Eigen::MatrixXd> qr(A);
    const Eigen::MatrixXd Q = qr.householderQ() * Eigen::MatrixXd::Identity(n, 6);
    const Eigen::MatrixXd R = qr.matrixQR().topLeftCorner(6, 6).triangularView<Eigen::Upper>();
    const Eigen::VectorXd meanRow = A.colwise().mean();
    Ptm out(w, h, PtmFormat::Lrgb);
    Eigen::MatrixXd I(n, 3);
    for (std::size_t q = 0; q < out.pixelCount(); ++q) {
        for (int i = 0; i < n; ++i)
            for (int c = 0; c < 3; ++c) I(i, c) = photos[std::size_t(i)].rgb[q * 3 + c] / 255.0;
        const Eigen::JacobiSVD<Eigen::MatrixXd> svd(Q.transpose() * I, Eigen::ComputeThinU | Eigen::ComputeThinV);
        Eigen::Vector3d c = svd.matrixV().col(0);
        Eigen::VectorXd a = R.triangularView<Eigen::Upper>().solve(svd.matrixU().col(0) * svd.singularValues()(0));
        if (c.sum() < 0) c = -c, a = -a;
        const double meanL = meanRow.dot(a), cmax = c.maxCoeff();
        const bool lit = svd.singularValues()(0) > 1e-9 && meanL > 1e-9 && cmax > 0;
        const double s = !lit ? 0.0 : meanUnit ? 1.0 / meanL : cmax;
        for (int k = 0; k < 6; ++k) out.plane(k)[q] = lit ? float(a(k) * s) : (k == 5 ? 1.0f : 0.0f);
        for (int k = 0; k < 3; ++k) out.plane(6 + k)[q] = lit ? float(std::max(0.0, c(k)) / s) : 0.0f;
    }
    return out;
}

// RMSE in 8-bit levels of `p` relit at each photo's light (clamped to [0, 1], as a viewer shows
// it) against the photos, over the pixels where `mask` is set (every pixel when empty).
double relitRmse(const Ptm& p, const std::vector<Photo>& photos, const std::vector<Vec3>& lights,
                 const std::vector<bool>& mask) {
    double sse = 0, count = 0;
    for (std::size_t i = 0; i < photos.size(); ++i) {
        const Vec3 l = normalized(lights[i]);
        const double row[6] = {double(l.x) * l.x, double(l.y) * l.y, double(l.x) * l.y, l.x, l.y, 1.0};
        for (std::size_t q = 0; q < p.pixelCount(); ++q) {
            if (!mask.empty() && !mask[q]) continue;
            for (int c = 0; c < 3; ++c) {
                double v = 0;
                if (p.kind() == PtmFormat::Lrgb) {
                    for (int k = 0; k < 6; ++k) v += row[k] * p.plane(k)[q];
                    v *= p.plane(6 + c)[q];
                } else {
                    for (int k = 0; k < 6; ++k) v += row[k] * p.plane(rgbCoeffPlane(c, k))[q];
                }
                const double e = std::clamp(v, 0.0, 1.0) * 255.0 - photos[i].rgb[q * 3 + c];
                sse += e * e, count += 1;
            }
        }
    }
    return std::sqrt(sse / count);
}

// A capture's photos, views of them for fitPtm, and its mask (pixels inside the object).
struct Capture {
    std::vector<Photo> photos;
    std::vector<ImageView> views;
    std::vector<bool> inside;
};
Capture readCapture(const std::string& root, const std::string& name) {
    Capture c;
    c.photos = readSet(root + "/" + name, name);
    for (const auto& p : c.photos) c.views.push_back(p.view());
    const Photo maskPng = readPng(root + "/" + name + "/" + name + ".mask.png");
    c.inside.resize(maskPng.rgb.size() / 3);
    for (std::size_t q = 0; q < c.inside.size(); ++q) c.inside[q] = maskPng.rgb[q * 3] >= 128;
    return c;
}

Ptm writtenAndReadBack(const Ptm& p, const WriteParams& o = {}) { return decodePtm(encodePtm(p, o)); }

std::string scales(const Ptm& p) {
    const PtmHeader h = parsePtmHeader(encodePtm(p));
    char buf[160];
    std::snprintf(buf, sizeof buf, "%.3g %.3g %.3g %.3g %.3g %.3g", double(h.info.scale[0]), double(h.info.scale[1]),
                  double(h.info.scale[2]), double(h.info.scale[3]), double(h.info.scale[4]), double(h.info.scale[5]));
    return buf;
}

}  // namespace

// The table of bench/RESULTS.md ("Fit fidelity"): what users keep is the file, so every figure
// relights the file as written and read back; the reference is the optimal bilinear LRGB from
// Eigen (the better of its two splits), written by the same writer.
TEST(Captures, WrittenLrgbIsWithinThreePercentOfTheQuantisedOptimum) {
    PTMKIT_REQUIRE_DATA(root, "captures");
    const auto lights = chromeLights(root).lights;
    std::printf(
        "| capture | region | RGB written / optimum | LRGB written | optimal bilinear LRGB, quantised | ratio |\n"
        "|---|---|---|---|---|---|\n");
    for (const char* name : {"rock", "gray", "buddha"}) {
        const Capture capture = readCapture(root, name);
        const auto& photos = capture.photos;
        const auto& views = capture.views;
        const auto& inside = capture.inside;
        FitParams o;
        o.kind = PtmFormat::Rgb;
        const Ptm rgb = fitPtm(views, lights, o);
        o.kind = PtmFormat::Lrgb;
        const Ptm lrgb = fitPtm(views, lights, o);
        const Ptm rgbFile = writtenAndReadBack(rgb), lrgbFile = writtenAndReadBack(lrgb);
        const Ptm refMean = writtenAndReadBack(referenceLrgb(photos, lights, true));
        const Ptm refMax = writtenAndReadBack(referenceLrgb(photos, lights, false));
        std::printf("(%s: LRGB scales %s; reference scales, mean-L split %s)\n", name, scales(lrgb).c_str(),
                    scales(referenceLrgb(photos, lights, true)).c_str());
        for (const bool masked : {true, false}) {
            const std::vector<bool> region = masked ? inside : std::vector<bool>{};
            // The RGB optimum: the per-channel least-squares fit in float, unquantised.
            const double rgbRatio = relitRmse(rgbFile, photos, lights, region) / relitRmse(rgb, photos, lights, region);
            const double ours = relitRmse(lrgbFile, photos, lights, region);
            const double ref =
                std::min(relitRmse(refMean, photos, lights, region), relitRmse(refMax, photos, lights, region));
            std::printf("(reference split mean L = 1: %.2f, largest colour component 1: %.2f)\n",
                        relitRmse(refMean, photos, lights, region), relitRmse(refMax, photos, lights, region));
            std::printf("| %s | %s | %.3f | %.2f | %.2f | %.3fx |\n", name, masked ? "mask" : "frame", rgbRatio, ours,
                        ref, ours / ref);
            EXPECT_LE(ours, ref * 1.03) << name << (masked ? " inside the mask" : " whole frame");
            // Measured 1.015-1.092 (the whole frame is mostly black, where the float error is
            // small and the 8-bit step shows most): a guard against a coarser RGB writer.
            EXPECT_LE(rgbRatio, 1.12) << name;
        }
    }
}

// JPEG_LRGB at quality 90 (the file as written and read back) against the raw LRGB file of the
// same fit, inside the masks and over the whole frame; prints the table of bench/RESULTS.md
// ("Fit fidelity", JPEG rows) with the file sizes and the encoder's time.
TEST(Captures, JpegLrgbAtQuality90IsWithinAQuarterOfTheRawFilesError) {
    PTMKIT_REQUIRE_DATA(root, "captures");
    const auto lights = chromeLights(root).lights;
    std::printf(
        "| capture | region | JPEG q90 | raw LRGB | ratio | JPEG bytes | encode s |\n|---|---|---|---|---|---|---|\n");
    for (const char* name : {"rock", "gray", "buddha"}) {
        const Capture c = readCapture(root, name);
        FitParams lrgbFit;
        lrgbFit.kind = PtmFormat::Lrgb;
        const Ptm lrgb = fitPtm(c.views, lights, lrgbFit);
        WriteParams jpeg;
        jpeg.format = FileFormat::JpegLrgb;
        jpeg.jpegQuality = 90;
        const auto start = std::chrono::steady_clock::now();
        const std::vector<std::uint8_t> bytes = encodePtm(lrgb, jpeg);
        const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        const Ptm jpegFile = decodePtm(bytes), rawFile = writtenAndReadBack(lrgb);
        for (const bool masked : {true, false}) {
            const std::vector<bool> region = masked ? c.inside : std::vector<bool>{};
            const double ours = relitRmse(jpegFile, c.photos, lights, region),
                         raw = relitRmse(rawFile, c.photos, lights, region);
            std::printf("| %s | %s | %.3f | %.3f | %.3fx | %zu | %.2f |\n", name, masked ? "mask" : "frame", ours, raw,
                        ours / raw, bytes.size(), seconds);
            EXPECT_LE(ours, raw * 1.25) << name << (masked ? " inside the mask" : " whole frame");
        }
    }
}

// The matte grey sphere: the normals of its LRGB file as written against the sphere's geometric
// normals from its mask's circle, and against the float model's. The file's normals are the
// model's (the quantisation no longer tilts them). The 12 lights span elevations 47°-82° only, so
// the quadratic terms are weakly determined and the biquadratic is often a saddle: its maximum
// over the disc lies on the rim (a horizontal normal), which gave median 38.0°, 90th percentile
// 70.2° (r < 0.7). Outside a concave peak the normal now comes from the linear terms
// (polynomialNormal). Measured (r < 0.7): median 18.9°, 90th percentile 38.5° (the file).
TEST(Captures, GraySphereNormalsOfTheFileAreTheModels) {
    PTMKIT_REQUIRE_DATA(root, "captures");
    const auto lights = chromeLights(root).lights;
    const auto photos = readSet(root + "/gray", "gray");
    std::vector<ImageView> views;
    for (const auto& p : photos) views.push_back(p.view());
    FitParams o;
    o.kind = PtmFormat::Lrgb;
    const Ptm model = fitPtm(views, lights, o), file = writtenAndReadBack(model);
    const Circle c = circleFromMask(readPng(root + "/gray/gray.mask.png").view());
    std::vector<double> medians;
    for (const bool written : {false, true})
        for (const double radius : {0.7, 0.9}) {
            const std::vector<float> normals = computeNormals(written ? file : model);
            std::vector<double> angles;
            for (int y = 0; y < file.height(); ++y)
                for (int x = 0; x < file.width(); ++x) {
                    const double nx = (x + 0.5 - c.x) / c.r, ny = -(y + 0.5 - c.y) / c.r, r2 = nx * nx + ny * ny;
                    if (r2 > radius * radius) continue;
                    const float* n = &normals[(std::size_t(y) * file.width() + x) * 3];
                    angles.push_back(angleDeg({n[0], n[1], n[2]}, {float(nx), float(ny), float(std::sqrt(1 - r2))}));
                }
            std::sort(angles.begin(), angles.end());
            const double median = angles[angles.size() / 2], p90 = angles[angles.size() * 9 / 10];
            std::printf(
                "gray sphere normals of the %s within r < %.1f (%zu pixels): median %.2f deg, 90th percentile %.2f "
                "deg\n",
                written ? "file" : "float model", radius, angles.size(), median, p90);
            if (radius == 0.7) {
                EXPECT_LT(median, 21.0) << (written ? "file" : "model");
                EXPECT_LT(p90, 41.0) << (written ? "file" : "model");
                medians.push_back(median);
            }
        }
    ASSERT_EQ(medians.size(), 2u);
    EXPECT_NEAR(medians[1], medians[0], 1.0) << "the file's normals should be the float model's";
}

#else
TEST(Captures, NeedsPhotoIo) { GTEST_SKIP() << "built without ptmkit::photo_io: the PNG captures cannot be decoded"; }
#endif
