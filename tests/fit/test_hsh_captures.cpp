// SPDX-License-Identifier: Apache-2.0
// HSH fits of the real captures (../shared/data/captures, 12 chrome-sphere lights), judged as
// written: the .rti file is read and relit by the independent implementation of hsh_reference.hpp,
// inside each object's mask, against the float least-squares optima computed here.
#include <gtest/gtest.h>

#ifdef PTMKIT_TEST_HAVE_PHOTO_IO

#include <cmath>
#include <cstdio>
#include <filesystem>

#include "capture_data.hpp"
#include "hsh_reference.hpp"
#include "ptm/hsh_fit.hpp"
#include "ptm_test/test_data.hpp"
#include "ptm_test/temp_dir.hpp"

using namespace ::ptm::test;

namespace {

// pinv(A) (cols × rows, row-major) by least squares against each unit vector.
std::vector<double> pseudoInverse(const std::vector<double>& a, int rows, int cols) {
    std::vector<double> p(std::size_t(cols) * rows);
    for (int i = 0; i < rows; ++i) {
        std::vector<double> e(std::size_t(rows), 0.0);
        e[std::size_t(i)] = 1;
        const auto x = ::ptm::test::leastSquares(a, rows, cols, e);
        for (int k = 0; k < cols; ++k) p[std::size_t(k) * rows + i] = x[std::size_t(k)];
    }
    return p;
}

struct Object {
    std::vector<Photo> photos;
    std::vector<std::size_t> inside;  // mask pixels
};

Object readObject(const std::string& root, const std::string& name) {
    Object o;
    o.photos = readSet(root + "/" + name, name);
    const Photo mask = readPng(root + "/" + name + "/" + name + ".mask.png");
    for (std::size_t q = 0; q < std::size_t(mask.w) * mask.h; ++q)
        if (mask.rgb[q * 3] >= 128) o.inside.push_back(q);
    return o;
}

// RMSE (8-bit levels) in the mask of the float least-squares fit with design rows `a` (N × cols);
// its coefficients ([0,1] units) into `fit` when given (an Rti of the photos' size).
double leastSquaresRmse(const Object& o, const std::vector<double>& a, int cols, ptm::Rti* fit = nullptr) {
    const int n = int(o.photos.size());
    const auto pinv = pseudoInverse(a, n, cols);
    double sse = 0;
    for (std::size_t q : o.inside)
        for (int c = 0; c < 3; ++c) {
            std::vector<double> x(std::size_t(cols), 0.0);
            for (int k = 0; k < cols; ++k)
                for (int i = 0; i < n; ++i)
                    x[std::size_t(k)] += pinv[std::size_t(k) * n + i] * o.photos[std::size_t(i)].rgb[q * 3 + c];
            if (fit)
                for (int k = 0; k < cols; ++k)
                    fit->coeffs[std::size_t(c * cols + k) * fit->pixelCount() + q] = float(x[std::size_t(k)] / 255);
            for (int i = 0; i < n; ++i) {
                double pred = 0;
                for (int k = 0; k < cols; ++k) pred += a[std::size_t(i) * cols + k] * x[std::size_t(k)];
                const double e = pred - o.photos[std::size_t(i)].rgb[q * 3 + c];
                sse += e * e;
            }
        }
    return std::sqrt(sse / (double(o.inside.size()) * 3 * n));
}

// RMSE (8-bit levels) in the mask of the written file, relit by the reference implementation.
double fileRmse(const Object& o, const std::string& path, const std::vector<ptm::Vec3>& lights) {
    const ::ptm::test::File f = ::ptm::test::read(path);
    double sse = 0;
    for (std::size_t i = 0; i < lights.size(); ++i) {
        const auto h = ::ptm::test::basis(lights[i]);
        for (std::size_t q : o.inside)
            for (int c = 0; c < 3; ++c) {
                const double e = ::ptm::test::relight(f, int(q % f.width), int(q / f.width), c, h) * 255 -
                                 o.photos[i].rgb[q * 3 + c];
                sse += e * e;
            }
    }
    return std::sqrt(sse / (double(o.inside.size()) * 3 * lights.size()));
}

}  // namespace

TEST(HshCaptures, WrittenFilesMeetTheirTargets) {
    PTMKIT_REQUIRE_DATA(root, "captures");
    const auto lights = chromeLights(root).lights;
    std::vector<double> hsh4, hsh9, biquad;
    for (const auto& l : lights) {
        const auto h = ::ptm::test::basis(l);
        hsh4.insert(hsh4.end(), h.begin(), h.begin() + 4);
        hsh9.insert(hsh9.end(), h.begin(), h.end());
        const double u = l.x, v = l.y;
        biquad.insert(biquad.end(), {u * u, v * v, u * v, u, v, 1.0});
    }
    const ::ptm::test::TempDir dir("hsh-captures");
    for (const std::string name : {"rock", "gray", "buddha"}) {
        const Object o = readObject(root, name);
        std::vector<ptm::ImageView> views;
        for (const auto& p : o.photos) views.push_back(p.view());
        // Plain least squares written with each term's min/max range (what writers without a ridge do).
        ptm::Rti plain;
        plain.width = o.photos[0].w, plain.height = o.photos[0].h, plain.bands = 3, plain.terms = 9;
        plain.coeffs.assign(plain.pixelCount() * 27, 0.0f);
        const double optimum4 = leastSquaresRmse(o, hsh4, 4), optimum9 = leastSquaresRmse(o, hsh9, 9, &plain);
        const std::string plainPath = (dir / (name + "-plain.rti")).string();
        ptm::writeRti(plainPath, plain);
        const double plainWritten = fileRmse(o, plainPath, lights);
        const double ptmRgb = leastSquaresRmse(o, biquad, 6);
        double written[2];
        for (int order : {2, 3}) {
            ptm::HshFitParams opt;
            opt.order = order;
            const ptm::HshFit fit = ptm::fitHsh(views, lights, opt);
            const std::string path = (dir / (name + std::to_string(order) + ".rti")).string();
            ptm::writeRti(path, fit.rti);
            written[order - 2] = fileRmse(o, path, lights);
            std::printf(
                "%-7s order %d: written %.3f (ridge %g, clip %g; whole image: written %.3f, float %.3f, LS %.3f)\n",
                name.c_str(), order, written[order - 2], fit.summary.ridge, fit.summary.clip,
                fit.summary.writtenRmse * 255, fit.summary.floatRmse * 255, fit.summary.leastSquaresRmse * 255);
        }
        std::printf(
            "%-7s in the mask, RMSE in 8-bit levels: HSH2 file %.3f / float LS %.3f = %.3f; HSH3 file %.3f "
            "(float LS %.3f) / RGB PTM float LS %.3f = %.3f\n",
            name.c_str(), written[0], optimum4, written[0] / optimum4, written[1], optimum9, ptmRgb,
            written[1] / ptmRgb);
        std::printf("%-7s plain least squares order 3 written with min/max ranges: %.3f (%.1fx its float fit)\n",
                    name.c_str(), plainWritten, plainWritten / optimum9);
        EXPECT_LE(written[0], 1.05 * optimum4) << name;
        EXPECT_LT(written[1], plainWritten) << name;
        EXPECT_LE(written[1], 0.95 * ptmRgb) << name;
    }
    std::filesystem::remove_all(dir);
}

#else
TEST(HshCaptures, NeedsPhotoIo) {
    GTEST_SKIP() << "built without ptmkit::photo_io: the PNG captures cannot be decoded";
}
#endif
