// SPDX-License-Identifier: Apache-2.0
// readPTM / writePTM: real file, round trips of every writable variant, ROIs, errors.

#include "test_precomp.hpp"

#include "ptm/format.hpp"

namespace opencv_test {
namespace {

TEST(Ptm_Read, tablet_matches_core_in_bgr_order) {
    PTM_REQUIRE_DATA(path, "ptm/tablet1.ptm");
    const Mat m = ptm::readPTM(path);
    ASSERT_EQ(m.type(), CV_32FC(9));
    ASSERT_EQ(m.size(), Size(512, 512));
    const ::ptm::Ptm core = ::ptm::readPtm(path);
    // Mat channels a0..a5, B, G, R; core planes a0..a5, R, G, B.
    const int planeOf[9] = {0, 1, 2, 3, 4, 5, 8, 7, 6};
    for (const Point& p : {Point(0, 0), Point(511, 511), Point(100, 300), Point(256, 17)})
        for (int c = 0; c < 9; ++c)
            ASSERT_EQ(m.ptr<float>(p.y)[p.x * 9 + c], core.at(planeOf[c], p.x, p.y)) << p << " channel " << c;
}

class Ptm_WriteRead : public ::testing::TestWithParam<int> {};

TEST_P(Ptm_WriteRead, round_trip_within_quantisation) {
    const int fileFormat = GetParam();
    const int channels = fileFormat == ptm::PTM_FILE_RGB ? 18 : 9;
    const Mat coeffs = syntheticCoeffs(Size(40, 24), channels);
    TempDir dir("write");
    ptm::writePTM(dir.file("a.ptm"), coeffs, fileFormat, 100);
    const Mat back = ptm::readPTM(dir.file("a.ptm"));
    ASSERT_EQ(back.type(), coeffs.type());
    ASSERT_EQ(back.size(), coeffs.size());
    // 8-bit storage: each coefficient within half a step of the file's scale (colour: 1/255),
    // JPEG more. The writer may clip a few outliers when that lowers the file's total error, so
    // values outside the written range are only counted (a coefficient's scale and bias are
    // shared by the three colour blocks of an RGB file).
    const ::ptm::PtmHeader header = ::ptm::readPtmHeader(dir.file("a.ptm"));
    const double slack = fileFormat == ptm::PTM_FILE_JPEG_LRGB ? 4.0 : 0.51;
    for (int c = 0; c < channels; ++c) {
        Mat a, b;
        extractChannel(coeffs, a, c);
        extractChannel(back, b, c);
        const bool colour = channels == 9 && c >= 6;
        const double step = colour ? 1.0 / 255 : double(header.info.scale[c % 6]) / 255;
        const double lo = colour ? 0.0 : -header.info.bias[c % 6] * step,
                     hi = colour ? 1.0 : (255 - header.info.bias[c % 6]) * step;
        int clipped = 0;
        for (int y = 0; y < a.rows; ++y)
            for (int x = 0; x < a.cols; ++x) {
                const float v = a.at<float>(y, x);
                if (v < lo - step / 2 || v > hi + step / 2) {
                    ++clipped;
                    continue;
                }
                ASSERT_LE(std::abs(v - b.at<float>(y, x)), slack * step + 1e-6)
                    << "channel " << c << " at " << Point(x, y);
            }
        EXPECT_LE(clipped, a.rows * a.cols / 50) << "channel " << c;
    }
}

INSTANTIATE_TEST_CASE_P(Ptm, Ptm_WriteRead,
                        ::testing::Values(int(ptm::PTM_FILE_AUTO), int(ptm::PTM_FILE_LRGB), int(ptm::PTM_FILE_RGB),
                                          int(ptm::PTM_FILE_JPEG_LRGB)));

TEST(Ptm_Write, roi_writes_only_the_roi) {
    const Mat big = syntheticCoeffs(Size(64, 48), 9);
    const Mat roi = big(Rect(5, 7, 30, 20));
    ASSERT_FALSE(roi.isContinuous());
    TempDir dir("roi");
    ptm::writePTM(dir.file("roi.ptm"), roi);
    ptm::writePTM(dir.file("copy.ptm"), roi.clone());
    const Mat a = ptm::readPTM(dir.file("roi.ptm")), b = ptm::readPTM(dir.file("copy.ptm"));
    ASSERT_EQ(a.size(), roi.size());
    EXPECT_EQ(maxAbsDiff(a, b), 0.0);
}

TEST(Ptm_Read, errors_name_the_file) {
    TempDir dir("readerr");
    expectCvError([&] { ptm::readPTM(dir.file("missing.ptm")); }, Error::StsError, "missing.ptm");
    {
        FILE* f = std::fopen(dir.file("bad.ptm").c_str(), "wb");
        ASSERT_TRUE(f);
        std::fputs("PTM_1.2\nPTM_FORMAT_LRGB\n4\n4\n1 1 1 1 1\n", f);
        std::fclose(f);
    }
    expectCvError([&] { ptm::readPTM(dir.file("bad.ptm")); }, Error::StsError, "bad.ptm");
}

TEST(Ptm_Write, rejects_bad_arguments) {
    TempDir dir("writeerr");
    const std::string out = dir.file("x.ptm");
    expectCvError([&] { ptm::writePTM(out, Mat()); }, Error::StsBadArg, "empty");
    expectCvError([&] { ptm::writePTM(out, Mat(4, 4, CV_8UC(9), Scalar::all(0))); }, Error::StsError, "CV_32F");
    expectCvError([&] { ptm::writePTM(out, Mat(4, 4, CV_32FC3, Scalar::all(0))); }, Error::StsError, "9");
    const Mat lrgb = syntheticCoeffs(Size(8, 8), 9), rgb = syntheticCoeffs(Size(8, 8), 18);
    expectCvError([&] { ptm::writePTM(out, lrgb, ptm::PTM_FILE_RGB); }, Error::StsBadArg, "CV_32FC(18)");
    expectCvError([&] { ptm::writePTM(out, rgb, ptm::PTM_FILE_JPEG_LRGB); }, Error::StsBadArg, "CV_32FC(9)");
    expectCvError([&] { ptm::writePTM(out, lrgb, 42); }, Error::StsOutOfRange, "fileFormat");
    expectCvError([&] { ptm::writePTM(out, lrgb, ptm::PTM_FILE_JPEG_LRGB, 0); }, Error::StsError, "jpegQuality");
    // A folder that does not exist: the core's error, translated.
    expectCvError([&] { ptm::writePTM(dir.file("no/such/dir/x.ptm"), lrgb); }, Error::StsError, "x.ptm");
    EXPECT_FALSE(std::filesystem::exists(out));
}

}  // namespace
}  // namespace opencv_test
