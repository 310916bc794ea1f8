// SPDX-License-Identifier: Apache-2.0
// The public headers compile as C++17 (OpenCV users build with either 17 or 20): CMake builds
// this file alone with CXX_STANDARD 17 and checks the standard it got.

#include "test_precomp.hpp"  // opencv2/ptm.hpp and the test framework, no core headers

#ifdef PTM_EXPECT_CPLUSPLUS
static_assert(__cplusplus == PTM_EXPECT_CPLUSPLUS, "this file must be compiled as the standard CMake asked for");
#endif

namespace opencv_test {
namespace {

TEST(Ptm_Headers, usable_from_cxx17) {
    // C++17 usage next to the API: class template argument deduction, structured bindings.
    cv::ptm::SynthesisParams params;
    params.blockSize = 16;
    const cv::Vec3f light(0.0f, 0.0f, 1.0f);
    cv::Mat coeffs(8, 8, CV_32FC(9), cv::Scalar::all(0));
    coeffs.forEach<cv::Vec<float, 9>>(
        [](cv::Vec<float, 9>& px, const int*) { px[5] = 1, px[6] = px[7] = px[8] = 0.5f; });
    cv::Mat img;
    cv::ptm::relight(coeffs, light, img);
    const auto [w, h] = std::pair{img.cols, img.rows};
    EXPECT_EQ(w, 8);
    EXPECT_EQ(h, 8);
    EXPECT_EQ(img.at<cv::Vec3b>(3, 3), cv::Vec3b(128, 128, 128));  // 0.5 · L(=1) · 255, rounded half up
    EXPECT_EQ(params.tolerance, 0.1);
}

}  // namespace
}  // namespace opencv_test
