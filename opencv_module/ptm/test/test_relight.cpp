// SPDX-License-Identifier: Apache-2.0
// relight / computeNormals against the core directly: same values, BGR order, ROIs, errors.

#include "test_precomp.hpp"

#include "ptm/format.hpp"
#include "ptm/relight.hpp"

namespace opencv_test {
namespace {

/// The core's relighting of the Mat's pixels, as a BGR Mat, through the planar core PTM.
Mat coreRelight8(const ::ptm::Ptm& p, const Vec3f& l, ::ptm::RelightMode mode) {
    ::ptm::RelightParams params;
    params.mode = mode;
    const std::vector<std::uint8_t> rgb = ::ptm::relight8(p, {l[0], l[1], l[2]}, params).pixels;
    Mat m(p.height(), p.width(), CV_8UC3, const_cast<std::uint8_t*>(rgb.data())), bgr;
    cvtColor(m, bgr, COLOR_RGB2BGR);
    return bgr;
}

/// The documented layout: the core plane held by Mat channel c of an n-channel coefficient Mat
/// (LRGB: a0..a5, B, G, R; RGB: blocks B, G, R of a0..a5; core: R, G, B).
int corePlane(int n, int c) { return n == 9 ? (c < 6 ? c : 14 - c) : 6 * (2 - c / 6) + c % 6; }

/// The coefficient Mat of a core PTM, built channel by channel from the documented layout.
Mat matOf(const ::ptm::Ptm& p) {
    const int n = p.planes();
    Mat m(p.height(), p.width(), CV_32FC(n));
    for (int y = 0; y < p.height(); ++y)
        for (int x = 0; x < p.width(); ++x)
            for (int c = 0; c < n; ++c) m.ptr<float>(y)[x * n + c] = p.at(corePlane(n, c), x, y);
    return m;
}

/// A core PTM holding the synthetic coefficients.
::ptm::Ptm corePtm(Size size, ::ptm::PtmFormat kind) {
    const Mat m = syntheticCoeffs(size, ::ptm::planeCount(kind));
    ::ptm::Ptm p(size.width, size.height, kind);
    const int n = p.planes();
    for (int y = 0; y < size.height; ++y)
        for (int x = 0; x < size.width; ++x)
            for (int c = 0; c < n; ++c) p.at(corePlane(n, c), x, y) = m.ptr<float>(y)[x * n + c];
    return p;
}

class Ptm_Relight : public ::testing::TestWithParam<std::tuple<::ptm::PtmFormat, int>> {};

TEST_P(Ptm_Relight, equals_core_in_bgr) {
    const auto [kind, mode] = GetParam();
    const ::ptm::Ptm p = corePtm(Size(37, 23), kind);
    const Mat coeffs = matOf(p);
    for (const Vec3f& l : {Vec3f(0, 0, 1), Vec3f(0.5f, -0.3f, 0.8f), Vec3f(-2, 1, 1), Vec3f(0.3f, 0.2f, -0.5f)}) {
        Mat img;
        ptm::relight(coeffs, l, img, mode);
        ASSERT_EQ(img.type(), CV_8UC3);
        ASSERT_EQ(img.size(), coeffs.size());
        EXPECT_EQ(maxAbsDiff(img, coreRelight8(p, l, ::ptm::RelightMode(mode))), 0.0) << l;
    }
}

INSTANTIATE_TEST_CASE_P(Ptm, Ptm_Relight,
                        ::testing::Combine(::testing::Values(::ptm::PtmFormat::Lrgb, ::ptm::PtmFormat::Rgb),
                                           ::testing::Values(int(ptm::RELIGHT_DEFAULT), int(ptm::RELIGHT_DIFFUSE_GAIN),
                                                             int(ptm::RELIGHT_SPECULAR), int(ptm::RELIGHT_NORMALS))));

TEST(Ptm_Relight, tablet_matches_core) {
    PTM_REQUIRE_DATA(path, "ptm/tablet1.ptm");
    const Mat coeffs = ptm::readPTM(path);
    const ::ptm::Ptm p = ::ptm::readPtm(path);
    const Vec3f l(0.4f, 0.5f, 0.77f);
    Mat img;
    ptm::relight(coeffs, l, img);
    EXPECT_EQ(maxAbsDiff(img, coreRelight8(p, l, ::ptm::RelightMode::Default)), 0.0);
    // A relit tablet is an image, not a flat colour.
    Scalar mean, dev;
    meanStdDev(img, mean, dev);
    EXPECT_GT(dev[1], 10.0);
}

TEST(Ptm_Relight, float_output_is_the_unrounded_image) {
    const Mat coeffs = syntheticCoeffs(Size(20, 16), 9);
    Mat f, b;
    ptm::relight(coeffs, Vec3f(0.2f, 0.1f, 1), f, ptm::RELIGHT_DEFAULT, CV_32F);
    ptm::relight(coeffs, Vec3f(0.2f, 0.1f, 1), b);
    ASSERT_EQ(f.type(), CV_32FC3);
    Mat f8;
    f.convertTo(f8, CV_8U, 255.0);  // round to nearest like the 8-bit path
    EXPECT_LE(maxAbsDiff(f8, b), 1.0);
    double lo, hi;
    minMaxLoc(f.reshape(1), &lo, &hi);
    EXPECT_GE(lo, 0.0);
    EXPECT_LE(hi, 1.0);
    // LRGB relights to colour · L: channel 0 of the output is B = channel 6 of the coefficients.
    const float* px = coeffs.ptr<float>(5) + 9 * 7;
    const float lu = 0.2f / std::sqrt(1.05f), lv = 0.1f / std::sqrt(1.05f);
    const float L = px[0] * lu * lu + px[1] * lv * lv + px[2] * lu * lv + px[3] * lu + px[4] * lv + px[5];
    EXPECT_NEAR(f.at<Vec3f>(5, 7)[0], px[6] * L, 1e-5);
    EXPECT_NEAR(f.at<Vec3f>(5, 7)[2], px[8] * L, 1e-5);
}

TEST(Ptm_Relight, roi_equals_roi_of_whole) {
    for (const int channels : {9, 18}) {
        const Mat coeffs = syntheticCoeffs(Size(50, 40), channels);
        const Rect r(3, 5, 31, 17);
        const Mat roi = coeffs(r);
        ASSERT_FALSE(roi.isContinuous());
        Mat whole, part, partF, wholeF;
        ptm::relight(coeffs, Vec3f(0.3f, -0.2f, 0.9f), whole);
        ptm::relight(roi, Vec3f(0.3f, -0.2f, 0.9f), part);
        EXPECT_EQ(maxAbsDiff(part, whole(r)), 0.0);
        // Into an ROI of a larger destination: only the ROI is written.
        Mat canvas(60, 60, CV_8UC3, Scalar(1, 2, 3));
        Mat dst = canvas(Rect(10, 10, r.width, r.height));
        ptm::relight(roi, Vec3f(0.3f, -0.2f, 0.9f), dst);
        EXPECT_EQ(maxAbsDiff(dst, whole(r)), 0.0);
        EXPECT_EQ(canvas.at<Vec3b>(0, 0), Vec3b(1, 2, 3));
        EXPECT_EQ(canvas.at<Vec3b>(10 + r.height, 10), Vec3b(1, 2, 3));
        Mat normals, roiNormals;
        ptm::computeNormals(coeffs, normals);
        ptm::computeNormals(roi, roiNormals);
        EXPECT_EQ(maxAbsDiff(roiNormals, normals(r)), 0.0);
    }
}

TEST(Ptm_Normals, equal_core_in_xyz_order) {
    for (const ::ptm::PtmFormat kind : {::ptm::PtmFormat::Lrgb, ::ptm::PtmFormat::Rgb}) {
        const ::ptm::Ptm p = corePtm(Size(29, 19), kind);
        Mat normals;
        ptm::computeNormals(matOf(p), normals);
        ASSERT_EQ(normals.type(), CV_32FC3);
        const std::vector<float> ref = ::ptm::computeNormals(p);
        const Mat refMat(p.height(), p.width(), CV_32FC3, const_cast<float*>(ref.data()));
        EXPECT_EQ(maxAbsDiff(normals, refMat), 0.0);
        // Unit vectors, never facing away; the synthetic surface tilts them both ways in x.
        double lo, hi;
        Mat xs, zs;
        extractChannel(normals, zs, 2);
        minMaxLoc(zs, &lo, &hi);
        EXPECT_GE(lo, 0.0);
        extractChannel(normals, xs, 0);
        minMaxLoc(xs, &lo, &hi);
        EXPECT_LT(lo, -0.1);
        EXPECT_GT(hi, 0.1);
        const Vec3f n = normals.at<Vec3f>(7, 3);
        EXPECT_NEAR(n.dot(n), 1.0f, 1e-5f);
    }
}

TEST(Ptm_Relight, rejects_bad_arguments) {
    const Mat coeffs = syntheticCoeffs(Size(8, 8), 9);
    Mat dst;
    expectCvError([&] { ptm::relight(Mat(), Vec3f(0, 0, 1), dst); }, Error::StsBadArg, "empty");
    expectCvError([&] { ptm::relight(Mat(8, 8, CV_32FC(6), Scalar::all(0)), Vec3f(0, 0, 1), dst); }, Error::StsError,
                  "channels");
    expectCvError([&] { ptm::relight(Mat(8, 8, CV_64FC(9), Scalar::all(0)), Vec3f(0, 0, 1), dst); }, Error::StsError,
                  "CV_32F");
    expectCvError([&] { ptm::relight(coeffs, Vec3f(0, 0, 1), dst, 17); }, Error::StsOutOfRange, "mode");
    expectCvError([&] { ptm::relight(coeffs, Vec3f(0, 0, 1), dst, ptm::RELIGHT_DEFAULT, CV_16U); }, Error::StsError,
                  "ddepth");
    // Core-side validation arrives as StsError with the core's message.
    expectCvError([&] { ptm::relight(coeffs, Vec3f(0, 0, 0), dst); }, Error::StsError, "light");
    ptm::RelightParams bad;
    bad.exponent = -1;
    expectCvError([&] { ptm::relight(coeffs, Vec3f(0, 0, 1), dst, ptm::RELIGHT_SPECULAR, CV_8U, bad); },
                  Error::StsError, "exponent");
    expectCvError([&] { ptm::computeNormals(Mat(), dst); }, Error::StsBadArg, "empty");
}

TEST(Ptm_Relight, in_place_on_the_coefficient_mat) {
    Mat m = syntheticCoeffs(Size(12, 10), 9);
    const Mat keep = m.clone();
    Mat expected;
    ptm::relight(keep, Vec3f(0, 0.3f, 1), expected);
    ptm::relight(m, Vec3f(0, 0.3f, 1), m);  // dst is reallocated: the coefficients stay readable
    EXPECT_EQ(maxAbsDiff(m, expected), 0.0);
}

}  // namespace
}  // namespace opencv_test
