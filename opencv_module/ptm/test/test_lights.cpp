// SPDX-License-Identifier: Apache-2.0
// estimateLightsFromSphere and readLightPositions: rendered spheres with known lights, the real
// chrome captures (lights, then a fit of the rock), .lp files, errors.

#include "test_precomp.hpp"

#include <fstream>

namespace opencv_test {
namespace {

using ptm::synthetic::chromeSphere;
using ptm::synthetic::chromeSphereMask;

double angleDegrees(const Vec3f& a, const Vec3f& b) {
    return std::acos(std::min(1.0, double(a.dot(b)) / (cv::norm(a) * cv::norm(b)))) * 180 / CV_PI;
}

TEST(Ptm_Lights, rendered_sphere_gives_back_its_lights) {
    const Mat lights = testLights();
    const Size size(140, 120);
    const Point2f centre(72, 58);
    std::vector<Mat> photos;
    for (int i = 0; i < lights.rows; ++i) photos.push_back(chromeSphere(size, centre, 50, Vec3f(lights.ptr<float>(i))));
    Mat estimated;
    ptm::estimateLightsFromSphere(photos, chromeSphereMask(size, centre, 50), estimated);
    ASSERT_EQ(estimated.type(), CV_32FC1);
    ASSERT_EQ(estimated.size(), Size(3, lights.rows));
    for (int i = 0; i < lights.rows; ++i)
        EXPECT_LT(angleDegrees(Vec3f(estimated.ptr<float>(i)), Vec3f(lights.ptr<float>(i))), 2.0) << "light " << i;
    // 16-bit, gray and ROI photos give the same directions.
    std::vector<Mat> gray16, rois;
    Mat canvas(size.height + 10, size.width + 20, CV_8UC3, Scalar::all(0));
    for (const Mat& p : photos) {
        Mat g;
        cvtColor(p, g, COLOR_BGR2GRAY);
        g.convertTo(g, CV_16U, 257);
        gray16.push_back(g);
        Mat roi = canvas.clone()(Rect(5, 5, size.width, size.height));
        p.copyTo(roi);
        rois.push_back(roi);
    }
    Mat fromGray, fromRoi;
    ptm::estimateLightsFromSphere(gray16, chromeSphereMask(size, centre, 50), fromGray);
    ptm::estimateLightsFromSphere(rois, chromeSphereMask(size, centre, 50), fromRoi);
    EXPECT_LT(maxAbsDiff(fromGray, estimated), 1e-3);
    EXPECT_EQ(maxAbsDiff(fromRoi, estimated), 0.0);
}

TEST(Ptm_Lights, rejects_bad_arguments) {
    const Size size(100, 100);
    const Point2f centre(50, 50);
    const std::vector<Mat> photos = {chromeSphere(size, centre, 40, Vec3f(0.2f, 0.3f, 0.9f)),
                                     Mat(size, CV_8UC3, Scalar::all(60))};  // no highlight
    const Mat mask = chromeSphereMask(size, centre, 40);
    Mat out;
    expectCvError([&] { ptm::estimateLightsFromSphere(photos, Mat(), out); }, Error::StsBadArg, "sphereMask is empty");
    expectCvError([&] { ptm::estimateLightsFromSphere(photos, Mat(size, CV_8UC3, Scalar::all(255)), out); },
                  Error::StsError, "CV_8UC1");
    expectCvError([&] { ptm::estimateLightsFromSphere(photos, mask(Rect(0, 0, 90, 100)), out); },
                  Error::StsUnmatchedSizes, "sphereMask is 90×100");
    expectCvError([&] { ptm::estimateLightsFromSphere(photos, mask, out); }, Error::StsError, "sphereImages[1]");
    expectCvError([&] { ptm::estimateLightsFromSphere(photos, Mat(size, CV_8UC1, Scalar(0)), out); }, Error::StsError,
                  "mask");
}

TEST(Ptm_Lights, read_lp_file) {
    TempDir dir("lp");
    for (const char* name : {"a b.png", "c.png"}) std::ofstream(dir.file(name)) << "x";
    {
        std::ofstream lp(dir.file("lights.lp"));
        lp << "2\r\na b.png 0,0 0 2\r\nC:\\shoot\\jpeg-exports\\c.png 0.6 0 0.8\r\n";
    }
    std::vector<String> files;
    Mat lights;
    ptm::readLightPositions(dir.file("lights.lp"), files, lights);
    ASSERT_EQ(files.size(), 2u);
    EXPECT_EQ(std::filesystem::path(files[0]).filename().string(), "a b.png");
    EXPECT_EQ(std::filesystem::path(files[1]).filename().string(), "c.png");
    ASSERT_EQ(lights.size(), Size(3, 2));
    EXPECT_EQ(Vec3f(lights.ptr<float>(0)), Vec3f(0, 0, 1));  // normalised
    EXPECT_NEAR(lights.at<float>(1, 0), 0.6f, 1e-6f);
    expectCvError([&] { ptm::readLightPositions(dir.file("none.lp"), files, lights); }, Error::StsError, "none.lp");
}

TEST(Ptm_Lights, real_capture_with_lights_from_chrome_sphere) {
    PTM_REQUIRE_DATA(chromeMask, "captures/chrome/chrome.mask.png");
    PTM_REQUIRE_DATA(rockDir, "captures/rock");
    const std::vector<Mat> chrome = readCapture("chrome"), rock = readCapture("rock");
    for (int i = 0; i < 12; ++i)
        ASSERT_FALSE(chrome[std::size_t(i)].empty() || rock[std::size_t(i)].empty()) << "image " << i;
    const Mat mask = imread(chromeMask, IMREAD_GRAYSCALE);
    Mat lights;
    ptm::estimateLightsFromSphere(chrome, mask, lights);
    ASSERT_EQ(lights.type(), CV_32FC1);
    ASSERT_EQ(lights.size(), Size(3, 12));
    for (int i = 0; i < 12; ++i) {
        const Vec3f l(lights.ptr<float>(i));
        EXPECT_NEAR(cv::norm(l), 1.0, 1e-4);
        // The README: elevations roughly 47°–82°.
        const double elevation = std::asin(double(l[2])) * 180 / CV_PI;
        EXPECT_GT(elevation, 40.0) << "light " << i;
        EXPECT_LT(elevation, 88.0) << "light " << i;
    }
    Mat coeffs;
    ptm::fitPTM(rock, lights, coeffs);
    ASSERT_EQ(coeffs.size(), rock[0].size());
    // The fit explains the photos: relit at each light, close to the photo (8-bit levels).
    Mat relit;
    ptm::relight(coeffs, Vec3f(lights.ptr<float>(4)), relit);
    const double rms = cv::norm(relit, rock[4], NORM_L2) / std::sqrt(double(relit.total() * 3));
    EXPECT_LT(rms, 12.0);
    EXPECT_TRUE(checkRange(coeffs));  // dark background: no NaN or infinity
}

}  // namespace
}  // namespace opencv_test
