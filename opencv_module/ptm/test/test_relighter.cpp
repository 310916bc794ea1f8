// SPDX-License-Identifier: Apache-2.0
// Relighter (createRelighter): the same bytes as cv::ptm::relight for every mode, depth and PTM kind,
// from several threads at once; its input checks.

#include "test_precomp.hpp"

#include <thread>

namespace opencv_test {
namespace {

const Vec3f kLights[] = {Vec3f(0, 0, 1), Vec3f(0.5f, -0.3f, 0.8f), Vec3f(-2, 1, 1), Vec3f(0.3f, 0.2f, -0.5f)};
const int kModes[] = {ptm::RELIGHT_DEFAULT, ptm::RELIGHT_DIFFUSE_GAIN, ptm::RELIGHT_SPECULAR, ptm::RELIGHT_NORMALS};

/// Parameters that differ from the defaults, so the test sees them being passed on.
ptm::RelightParams unusualParams() {
    ptm::RelightParams p;
    p.gain = 3.5f;
    p.kd = 0.6f;
    p.ks = 0.9f;
    p.exponent = 20.0f;
    return p;
}

class Ptm_Relighter : public ::testing::TestWithParam<std::tuple<int, int, int>> {};

TEST_P(Ptm_Relighter, equals_relight_bytes) {
    const auto [channels, mode, ddepth] = GetParam();
    const Mat whole = syntheticCoeffs(Size(61, 43), channels, 5);
    const Mat coeffs = whole(Rect(2, 3, 53, 37));  // an ROI: the planar copy must take the right pixels
    const Ptr<ptm::Relighter> relighter = ptm::createRelighter(coeffs);
    ASSERT_FALSE(relighter.empty());
    EXPECT_FALSE(relighter->empty());
    for (const ptm::RelightParams& params : {ptm::RelightParams(), unusualParams()})
        for (const Vec3f& l : kLights) {
            Mat expected, got;
            ptm::relight(coeffs, l, expected, mode, ddepth, params);
            relighter->relight(l, got, mode, ddepth, params);
            ASSERT_EQ(got.type(), CV_MAKETYPE(ddepth, 3));
            ASSERT_EQ(got.size(), coeffs.size());
            // Bytes, not values: NaN-free float images compare bit for bit through memcmp per row.
            for (int y = 0; y < got.rows; ++y)
                ASSERT_EQ(std::memcmp(got.ptr(y), expected.ptr(y), got.cols * got.elemSize()), 0)
                    << "row " << y << ", light " << l;
        }
}

INSTANTIATE_TEST_CASE_P(Ptm, Ptm_Relighter,
                        ::testing::Combine(::testing::Values(9, 18), ::testing::ValuesIn(kModes),
                                           ::testing::Values(CV_8U, CV_32F)));

TEST(Ptm_Relighter, default_arguments_are_relights) {
    const Mat coeffs = syntheticCoeffs(Size(30, 20), 9);
    Mat expected, got;
    ptm::relight(coeffs, Vec3f(0.1f, 0.2f, 1), expected);
    ptm::createRelighter(coeffs)->relight(Vec3f(0.1f, 0.2f, 1), got);
    ASSERT_EQ(got.type(), CV_8UC3);
    EXPECT_EQ(maxAbsDiff(got, expected), 0.0);
}

TEST(Ptm_Relighter, keeps_its_own_copy) {
    Mat coeffs = syntheticCoeffs(Size(24, 16), 18);
    const Ptr<ptm::Relighter> relighter = ptm::createRelighter(coeffs);
    Mat expected, got;
    ptm::relight(coeffs, Vec3f(0, 0.4f, 1), expected);
    coeffs.reshape(1).setTo(0);  // (setTo takes at most 4 channels)
    relighter->relight(Vec3f(0, 0.4f, 1), got);
    EXPECT_EQ(maxAbsDiff(got, expected), 0.0);
}

TEST(Ptm_Relighter, concurrent_calls_give_the_sequential_images) {
    const Mat coeffs = syntheticCoeffs(Size(97, 71), 9, 7);
    const Ptr<const ptm::Relighter> relighter = ptm::createRelighter(coeffs);
    constexpr int kThreads = 4, kRounds = 6;
    // Each thread renders its own light sweep (every mode, both depths) many times over.
    std::vector<std::vector<Mat>> results(kThreads);
    std::vector<std::thread> threads;
    for (int t = 0; t < kThreads; ++t)
        threads.emplace_back([&, t] {
            for (int round = 0; round < kRounds; ++round)
                for (int mode : kModes)
                    for (int ddepth : {CV_8U, CV_32F}) {
                        Mat img;
                        relighter->relight(Vec3f(0.1f * float(t), -0.05f * float(round), 1), img, mode, ddepth);
                        results[std::size_t(t)].push_back(img);
                    }
        });
    for (std::thread& th : threads) th.join();
    for (int t = 0; t < kThreads; ++t) {
        std::size_t i = 0;
        for (int round = 0; round < kRounds; ++round)
            for (int mode : kModes)
                for (int ddepth : {CV_8U, CV_32F}) {
                    Mat expected;
                    ptm::relight(coeffs, Vec3f(0.1f * float(t), -0.05f * float(round), 1), expected, mode, ddepth);
                    ASSERT_LT(i, results[std::size_t(t)].size());
                    EXPECT_EQ(maxAbsDiff(results[std::size_t(t)][i++], expected), 0.0)
                        << "thread " << t << " round " << round << " mode " << mode << " ddepth " << ddepth;
                }
    }
}

TEST(Ptm_Relighter, rejects_bad_arguments) {
    expectCvError([] { ptm::createRelighter(Mat()); }, Error::StsBadArg, "createRelighter: coeffs is empty");
    expectCvError([] { ptm::createRelighter(Mat(8, 8, CV_32FC(6), Scalar::all(0))); }, Error::StsError, "channels");
    expectCvError([] { ptm::createRelighter(Mat(8, 8, CV_64FC(9), Scalar::all(0))); }, Error::StsError, "CV_32F");
    const Ptr<ptm::Relighter> relighter = ptm::createRelighter(syntheticCoeffs(Size(8, 8), 9));
    Mat dst;
    expectCvError([&] { relighter->relight(Vec3f(0, 0, 1), dst, 17); }, Error::StsOutOfRange, "mode");
    expectCvError([&] { relighter->relight(Vec3f(0, 0, 1), dst, ptm::RELIGHT_DEFAULT, CV_16U); }, Error::StsError,
                  "ddepth");
    expectCvError([&] { relighter->relight(Vec3f(0, 0, 0), dst); }, Error::StsError, "light");
    ptm::RelightParams bad;
    bad.exponent = -1;
    expectCvError([&] { relighter->relight(Vec3f(0, 0, 1), dst, ptm::RELIGHT_SPECULAR, CV_8U, bad); }, Error::StsError,
                  "exponent");
}

}  // namespace
}  // namespace opencv_test
