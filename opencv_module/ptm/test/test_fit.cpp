// SPDX-License-Identifier: Apache-2.0
// fitPTM: recovery of known PTMs from rendered
// images in every sample type, ROIs, errors.

#include "test_precomp.hpp"

namespace opencv_test {
namespace {

/// The images of `coeffs` under each light of `lights`, as `type` (8U/16U/32F, 1 or 3 channels).
std::vector<Mat> render(const Mat& coeffs, const Mat& lights, int type) {
    std::vector<Mat> images;
    for (int i = 0; i < lights.rows; ++i) {
        Mat f, out;
        ptm::relight(coeffs, Vec3f(lights.ptr<float>(i)), f, ptm::RELIGHT_DEFAULT, CV_32F);
        if (CV_MAT_CN(type) == 1) cvtColor(f, f, COLOR_BGR2GRAY);
        const int depth = CV_MAT_DEPTH(type);
        f.convertTo(out, depth, depth == CV_8U ? 255.0 : depth == CV_16U ? 65535.0 : 1.0);
        images.push_back(out);
    }
    return images;
}

/// RMS difference between relit `a` and `b` over the given lights, in [0,1] units.
double relightRms(const Mat& a, const Mat& b, const Mat& lights) {
    double sum = 0;
    for (int i = 0; i < lights.rows; ++i) {
        Mat ia, ib;
        ptm::relight(a, Vec3f(lights.ptr<float>(i)), ia, ptm::RELIGHT_DEFAULT, CV_32F);
        ptm::relight(b, Vec3f(lights.ptr<float>(i)), ib, ptm::RELIGHT_DEFAULT, CV_32F);
        const double n = cv::norm(ia, ib, NORM_L2);
        sum += n * n / double(ia.total() * 3);
    }
    return std::sqrt(sum / lights.rows);
}

class Ptm_Fit : public ::testing::TestWithParam<int> {};

TEST_P(Ptm_Fit, recovers_rendered_ptm) {
    const int type = GetParam();
    const Mat truth = syntheticCoeffs(Size(33, 21), 18);  // RGB: renders exactly without clamping
    const Mat lights = testLights();
    const std::vector<Mat> images = render(truth, lights, type);
    Mat rgb, lrgb;
    ptm::fitPTM(images, lights, rgb, ptm::PTM_RGB);
    ptm::fitPTM(images, lights, lrgb, ptm::PTM_LRGB);
    ASSERT_EQ(rgb.type(), CV_32FC(18));
    ASSERT_EQ(lrgb.type(), CV_32FC(9));
    ASSERT_EQ(rgb.size(), truth.size());
    const double quant = CV_MAT_DEPTH(type) == CV_8U ? 1.0 / 255 : 1e-4;
    const double gray = CV_MAT_CN(type) == 1 ? 1.0 : 0.0;
    if (gray == 0) {
        // Colour images of an RGB PTM: the fit reproduces every input (up to quantisation).
        EXPECT_LT(relightRms(rgb, truth, lights), 0.6 * quant + 1e-5);
        if (CV_MAT_DEPTH(type) == CV_32F) {
            EXPECT_LT(maxAbsDiff(rgb, truth), 1e-3);
        }
    }
    // The fits relight like the inputs they came from.
    for (int i = 0; i < lights.rows; i += 5) {
        Mat relit, input;
        ptm::relight(rgb, Vec3f(lights.ptr<float>(i)), relit, ptm::RELIGHT_DEFAULT, CV_32F);
        images[std::size_t(i)].convertTo(input, CV_32F,
                                         CV_MAT_DEPTH(type) == CV_8U    ? 1.0 / 255
                                         : CV_MAT_DEPTH(type) == CV_16U ? 1.0 / 65535
                                                                        : 1.0);
        if (gray != 0) cvtColor(input, input, COLOR_GRAY2BGR);
        EXPECT_LT(cv::norm(relit, input, NORM_INF), 2 * quant + 1e-4) << "light " << i;
    }
}

INSTANTIATE_TEST_CASE_P(Ptm, Ptm_Fit, ::testing::Values(CV_8UC3, CV_16UC3, CV_32FC3, CV_8UC1, CV_32FC1));

TEST(Ptm_Fit, bgr_order_and_normalised_lights) {
    // One pure-blue LRGB pixel pattern: the B coefficient channel (6) holds the colour.
    Mat truth = syntheticCoeffs(Size(16, 12), 9);
    truth.forEach<Vec<float, 9>>([](Vec<float, 9>& px, const int*) { px[7] = px[8] = 0.0f; });
    const Mat lights = testLights();
    const std::vector<Mat> images = render(truth, lights, CV_32FC3);
    Mat fit, fitScaled;
    ptm::fitPTM(images, lights, fit);
    ptm::fitPTM(images, lights * 3.0, fitScaled);  // not unit length: normalised by fitPTM
    EXPECT_LT(maxAbsDiff(fit, fitScaled), 1e-5);
    Mat g, r, b;
    extractChannel(fit, b, 6);
    extractChannel(fit, g, 7);
    extractChannel(fit, r, 8);
    EXPECT_GT(cv::norm(b, NORM_INF), 0.1);
    EXPECT_LT(cv::norm(g, NORM_INF), 1e-5);
    EXPECT_LT(cv::norm(r, NORM_INF), 1e-5);
    // lights as N×1 CV_32FC3 are accepted too.
    Mat fit3;
    ptm::fitPTM(images, lights.reshape(3, lights.rows), fit3);
    EXPECT_EQ(maxAbsDiff(fit, fit3), 0.0);
    // And CV_64F (numpy's default float, as cv2 passes it): the same fit (the lights are floats).
    Mat lights64, fit64;
    lights.convertTo(lights64, CV_64F);
    ptm::fitPTM(images, lights64, fit64);
    EXPECT_EQ(maxAbsDiff(fit, fit64), 0.0);
}

TEST(Ptm_Fit, roi_images_equal_copies) {
    const Mat truth = syntheticCoeffs(Size(40, 30), 18);
    const Mat lights = testLights();
    const std::vector<Mat> images = render(truth, lights, CV_8UC3);
    std::vector<Mat> rois, copies;
    const Rect r(4, 3, 25, 19);
    for (const Mat& m : images) rois.push_back(m(r)), copies.push_back(m(r).clone());
    ASSERT_FALSE(rois[0].isContinuous());
    Mat a, b;
    ptm::fitPTM(rois, lights, a, ptm::PTM_RGB);
    ptm::fitPTM(copies, lights, b, ptm::PTM_RGB);
    EXPECT_EQ(maxAbsDiff(a, b), 0.0);
}

TEST(Ptm_Fit, rejects_bad_arguments) {
    const Mat truth = syntheticCoeffs(Size(10, 8), 9);
    const Mat lights = testLights();
    const std::vector<Mat> images = render(truth, lights, CV_8UC3);
    Mat out;
    const std::vector<Mat> five(images.begin(), images.begin() + 5);
    expectCvError([&] { ptm::fitPTM(five, lights.rowRange(0, 5), out); }, Error::StsError, "at least 6 images");
    expectCvError([&] { ptm::fitPTM(images, lights.rowRange(0, 11), out); }, Error::StsUnmatchedSizes, "11 light");
    expectCvError([&] { ptm::fitPTM(std::vector<Mat>(), lights, out); }, Error::StsBadArg, "empty");
    expectCvError([&] { ptm::fitPTM(images[0], lights, out); }, Error::StsBadArg, "sequence");
    std::vector<Mat> mixed = images;
    mixed[3] = Mat(9, 10, CV_8UC3, Scalar::all(0));
    expectCvError([&] { ptm::fitPTM(mixed, lights, out); }, Error::StsUnmatchedSizes, "images[3]");
    mixed[3] = Mat(8, 10, CV_16UC3, Scalar::all(0));
    expectCvError([&] { ptm::fitPTM(mixed, lights, out); }, Error::StsUnmatchedFormats, "images[3]");
    mixed[3] = Mat();
    expectCvError([&] { ptm::fitPTM(mixed, lights, out); }, Error::StsBadArg, "images[3] is empty");
    std::vector<Mat> wrongDepth;
    for (const Mat& m : images) wrongDepth.push_back(Mat(m.size(), CV_64FC3, Scalar::all(0.5)));
    expectCvError([&] { ptm::fitPTM(wrongDepth, lights, out); }, Error::StsUnsupportedFormat, "depth");
    expectCvError([&] { ptm::fitPTM(images, Mat(12, 2, CV_32F, Scalar::all(1)), out); }, Error::StsBadArg, "N×3");
    expectCvError([&] { ptm::fitPTM(images, Mat(12, 3, CV_32S, Scalar::all(1)), out); }, Error::StsBadArg, "N×3");
    expectCvError([&] { ptm::fitPTM(images, lights, out, 7); }, Error::StsError, "format");
    // Degenerate lights (all the same): the core's diagnosis, as StsError.
    Mat same(12, 3, CV_32F);
    for (int i = 0; i < 12; ++i) same.row(i) = Mat(Matx13f(0.1f, 0.2f, 0.9f));
    try {
        ptm::fitPTM(images, same, out);
        ADD_FAILURE() << "degenerate lights accepted";
    } catch (const cv::Exception& e) {
        EXPECT_EQ(e.code, Error::StsError) << e.what();
    }
}

}  // namespace
}  // namespace opencv_test
