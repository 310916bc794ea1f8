// SPDX-License-Identifier: Apache-2.0
// fitPTM with near lights (FitParams::imageWidth): on the core tests' rendered dome capture the fit
// with the lamps' positions removes the "spotlight" the directional fit leaves; positions in any unit;
// bad geometry is a cv::Exception naming the light.

#include "test_precomp.hpp"

#include "../../../tests/fit/near_capture.hpp"

namespace opencv_test {
namespace {

std::vector<Mat> bgrPhotos(const ::ptm::test::NearCapture& c) {
    std::vector<Mat> out;
    for (const auto& p : c.photos) {
        Mat bgr;
        cvtColor(Mat(c.height, c.width, CV_8UC3, const_cast<std::uint8_t*>(p.data())), bgr, COLOR_RGB2BGR);
        out.push_back(bgr);
    }
    return out;
}

Mat rows(const std::vector<::ptm::Vec3>& v, double scale) {
    Mat m(int(v.size()), 3, CV_64F);
    for (int i = 0; i < m.rows; ++i)
        for (int k = 0; k < 3; ++k)
            m.at<double>(i, k) = scale * double(k == 0   ? v[std::size_t(i)].x
                                                : k == 1 ? v[std::size_t(i)].y
                                                         : v[std::size_t(i)].z);
    return m;
}

/// Relit from (0,0,1) against the truth (exposure · albedo · n_z), RMSE in 8-bit levels.
double overheadRmse(const Mat& coeffs, const ::ptm::test::NearCapture& c, double exposure = 0.62) {
    Mat relit;
    ptm::relight(coeffs, Vec3f(0, 0, 1), relit, ptm::RELIGHT_DEFAULT, CV_32F);
    double se = 0;
    for (int y = 0; y < c.height; ++y)
        for (int x = 0; x < c.width; ++x) {
            const std::size_t q = std::size_t(y) * c.width + x;
            const Vec3f bgr = relit.at<Vec3f>(y, x);
            for (int ch = 0; ch < 3; ++ch) {
                const double t = exposure * c.albedo[q * 3 + ch] * c.normals[q].z;
                const double e = (std::min(1.0, std::max(0.0, double(bgr[2 - ch]))) - t) * 255;
                se += e * e;
            }
        }
    return std::sqrt(se / (3.0 * c.width * c.height));
}

TEST(Ptm_FitNear, positions_beat_the_directions_from_the_centre) {
    const auto c = ::ptm::test::renderNearCapture(96, 96, ::ptm::test::spreadLights(30), 1.5);
    const std::vector<Mat> photos = bgrPhotos(c);
    for (int format : {ptm::PTM_RGB, ptm::PTM_LRGB}) {
        Mat directional, nearMm, nearWidths;
        ptm::fitPTM(photos, rows(c.centreDirections, 1), directional, format);
        ptm::FitParams mm;
        mm.imageWidth = 200;  // the capture's positions are in image widths: in mm for a 200 mm image
        ptm::fitPTM(photos, rows(c.lamps.positions, 200), nearMm, format, mm);
        ptm::FitParams widths;
        widths.imageWidth = 1;
        ptm::fitPTM(photos, rows(c.lamps.positions, 1), nearWidths, format, widths);
        const double eDirectional = overheadRmse(directional, c), eNear = overheadRmse(nearMm, c);
        std::printf(
            "fitPTM %s relit (0,0,1): RMSE %.2f levels with the directions from the centre, %.2f with positions\n",
            format == ptm::PTM_RGB ? "RGB" : "LRGB", eDirectional, eNear);
        EXPECT_GT(eDirectional, 6.0);
        EXPECT_LT(eNear, 3.0);
        // The unit does not matter, only positions relative to the image width.
        EXPECT_LT(maxAbsDiff(nearMm, nearWidths), 1e-4);
    }
    // Without an image width the rows are directions: today's fit.
    Mat a, b;
    ptm::fitPTM(photos, rows(c.centreDirections, 1), a, ptm::PTM_RGB);
    ptm::fitPTM(photos, rows(c.centreDirections, 1), b, ptm::PTM_RGB, ptm::FitParams());
    EXPECT_EQ(maxAbsDiff(a, b), 0.0);
}

TEST(Ptm_FitNear, bad_geometry_names_the_light) {
    const auto c = ::ptm::test::renderNearCapture(24, 16, ::ptm::test::spreadLights(10), 1.5);
    const std::vector<Mat> photos = bgrPhotos(c);
    ptm::FitParams p;
    p.imageWidth = 1;
    Mat below = rows(c.lamps.positions, 1), out;
    below.at<double>(2, 2) = -0.5;
    expectCvError([&] { ptm::fitPTM(photos, below, out, ptm::PTM_RGB, p); }, Error::StsError, "light 2");
    ptm::FitParams plane = p;
    plane.planeHeight = 5;  // every lamp below the plane
    expectCvError([&] { ptm::fitPTM(photos, rows(c.lamps.positions, 1), out, ptm::PTM_RGB, plane); }, Error::StsError,
                  "object plane");
    ptm::FitParams negative;
    negative.imageWidth = -1;
    expectCvError([&] { ptm::fitPTM(photos, rows(c.lamps.positions, 1), out, ptm::PTM_RGB, negative); },
                  Error::StsError, "imageWidth");
}

}  // namespace
}  // namespace opencv_test
