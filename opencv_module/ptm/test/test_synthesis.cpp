// SPDX-License-Identifier: Apache-2.0
// synthesizePTM / applySynthesisMap: shapes, the map's meaning, determinism, defaults, errors.

#include "test_precomp.hpp"

#include "ptm/synth.hpp"

namespace opencv_test {
namespace {

ptm::SynthesisParams smallParams() {
    ptm::SynthesisParams p;
    p.blockSize = 12;
    p.seed = 5;
    return p;
}

TEST(Ptm_Synthesis, defaults_mirror_the_engine) {
    const ptm::SynthesisParams cvp;
    const ::ptm::SynthesisParams core;
    EXPECT_EQ(cvp.blockSize, core.block);
    EXPECT_EQ(cvp.overlap, core.overlap);
    EXPECT_EQ(cvp.tolerance, core.tolerance);
    EXPECT_EQ(cvp.seam, int(core.seam));
    EXPECT_EQ(cvp.feather, core.feather);
    EXPECT_EQ(cvp.search, int(core.search));
    EXPECT_EQ(uint64(cvp.seed), core.seed);
    EXPECT_EQ(cvp.tileable, core.tileable);
    EXPECT_EQ(cvp.wrapExample, core.wrapExample);
    EXPECT_EQ(cvp.featureSpace, int(core.features.space));
    EXPECT_EQ(cvp.basis, int(core.features.basis));
    EXPECT_EQ(cvp.colorWeight, core.features.colourWeight);
    EXPECT_EQ(cvp.canonicalSplit, core.features.canonical);
    EXPECT_EQ(cvp.preventVerbatim, core.preventVerbatim);
    EXPECT_EQ(cvp.verbatimRadius, core.verbatimRadius);
    EXPECT_EQ(cvp.errorFloor, core.errorFloor);
}

TEST(Ptm_Synthesis, result_and_map_describe_each_other) {
    for (const int channels : {9, 18}) {
        const Mat example = syntheticCoeffs(Size(48, 40), channels);
        Mat result, map;
        ptm::synthesizePTM(example, Size(70, 55), result, smallParams(), map);
        ASSERT_EQ(result.type(), example.type());
        ASSERT_EQ(result.size(), Size(70, 55));
        ASSERT_EQ(map.type(), CV_32FC2);
        ASSERT_EQ(map.size(), Size(70, 55));
        // Hard cuts: every output pixel is a copy of the example pixel the map names, so it
        // relights the same (LRGB pixels may be rescaled between L and colour: compare images).
        Mat fromMap;
        ptm::applySynthesisMap(map, example, fromMap);
        ASSERT_EQ(fromMap.type(), example.type());
        for (const Vec3f& l : {Vec3f(0, 0, 1), Vec3f(0.6f, 0.3f, 0.7f)}) {
            Mat a, b;
            ptm::relight(result, l, a, ptm::RELIGHT_DEFAULT, CV_32F);
            ptm::relight(fromMap, l, b, ptm::RELIGHT_DEFAULT, CV_32F);
            EXPECT_LT(maxAbsDiff(a, b), 1e-5) << channels << " channels, light " << l;
        }
        // The map uses many different sources (not one verbatim copy).
        double lo, hi;
        Mat xs;
        extractChannel(map, xs, 0);
        minMaxLoc(xs, &lo, &hi);
        EXPECT_GE(lo, 0.0);
        EXPECT_LT(hi, 48.0);
        EXPECT_GT(hi - lo, 10.0);
    }
}

TEST(Ptm_Synthesis, same_seed_same_result_on_any_thread_count) {
    const Mat example = syntheticCoeffs(Size(48, 48), 9, 3);
    const int threads = getNumThreads();
    Mat a, b, c;
    setNumThreads(1);
    ptm::synthesizePTM(example, Size(64, 64), a, smallParams());
    setNumThreads(4);
    ptm::synthesizePTM(example, Size(64, 64), b, smallParams());
    setNumThreads(threads);
    EXPECT_EQ(maxAbsDiff(a, b), 0.0);
    ptm::SynthesisParams other = smallParams();
    other.seed = 6;
    ptm::synthesizePTM(example, Size(64, 64), c, other);
    EXPECT_GT(maxAbsDiff(a, c), 0.0);
}

TEST(Ptm_Synthesis, example_roi_equals_copy) {
    const Mat big = syntheticCoeffs(Size(70, 60), 9);
    const Mat roi = big(Rect(7, 9, 45, 40));
    ASSERT_FALSE(roi.isContinuous());
    Mat a, b, ma, mb;
    ptm::synthesizePTM(roi, Size(50, 50), a, smallParams(), ma);
    ptm::synthesizePTM(roi.clone(), Size(50, 50), b, smallParams(), mb);
    EXPECT_EQ(maxAbsDiff(a, b), 0.0);
    EXPECT_EQ(maxAbsDiff(ma, mb), 0.0);
}

TEST(Ptm_Synthesis, tablet_tileable) {
    PTM_REQUIRE_DATA(path, "ptm/tablet1.ptm");
    const Mat example = ptm::readPTM(path)(Rect(128, 128, 128, 128));
    ptm::SynthesisParams p;
    p.tileable = true;
    p.seed = 11;
    Mat result, map;
    ptm::synthesizePTM(example, Size(160, 160), result, p, map);
    ASSERT_EQ(result.size(), Size(160, 160));
    // Tileable: the wrap-around seam (last column next to the first) is no worse than a typical
    // column step inside the result.
    Mat img;
    ptm::relight(result, Vec3f(0.3f, 0.4f, 0.87f), img, ptm::RELIGHT_DEFAULT, CV_32F);
    const double wrap = cv::norm(img.col(159), img.col(0), NORM_L2);
    double inside = 0;
    for (int x = 0; x + 1 < 160; ++x) inside += cv::norm(img.col(x), img.col(x + 1), NORM_L2);
    EXPECT_LT(wrap, 3.0 * inside / 159);
}

TEST(Ptm_Synthesis, apply_map_to_other_images) {
    const Mat example = syntheticCoeffs(Size(40, 40), 9);
    Mat result, map;
    ptm::synthesizePTM(example, Size(50, 45), result, smallParams(), map);
    // An 8-bit label image and a float normal map follow the same map.
    Mat labels(40, 40, CV_8UC1), normals, mappedLabels, mappedNormals;
    for (int y = 0; y < 40; ++y)
        for (int x = 0; x < 40; ++x) labels.at<uchar>(y, x) = uchar(x + 40 * (y % 6));
    ptm::computeNormals(example, normals);
    ptm::applySynthesisMap(map, labels, mappedLabels);
    ptm::applySynthesisMap(map, normals, mappedNormals);
    ASSERT_EQ(mappedLabels.type(), CV_8UC1);
    ASSERT_EQ(mappedNormals.type(), CV_32FC3);
    for (const Point& p : {Point(0, 0), Point(49, 44), Point(17, 30)}) {
        const Vec2f s = map.at<Vec2f>(p);
        EXPECT_EQ(mappedLabels.at<uchar>(p), labels.at<uchar>(int(s[1]), int(s[0]))) << p;
        EXPECT_EQ(mappedNormals.at<Vec3f>(p), normals.at<Vec3f>(int(s[1]), int(s[0]))) << p;
    }
    Mat synthNormals;
    ptm::computeNormals(result, synthNormals);
    EXPECT_LT(maxAbsDiff(synthNormals, mappedNormals), 1e-4);
}

TEST(Ptm_Synthesis, rejects_bad_arguments) {
    const Mat example = syntheticCoeffs(Size(40, 40), 9);
    Mat out, map;
    expectCvError([&] { ptm::synthesizePTM(Mat(), Size(10, 10), out); }, Error::StsBadArg, "empty");
    expectCvError([&] { ptm::synthesizePTM(example, Size(0, 10), out); }, Error::StsError, "size");
    ptm::SynthesisParams p = smallParams();
    p.blockSize = 64;  // larger than the example: the core says so
    expectCvError([&] { ptm::synthesizePTM(example, Size(80, 80), out, p); }, Error::StsError, "block");
    p = smallParams();
    p.seam = 5;
    expectCvError([&] { ptm::synthesizePTM(example, Size(80, 80), out, p); }, Error::StsOutOfRange, "seam");
    p = smallParams();
    p.basis = -1;
    expectCvError([&] { ptm::synthesizePTM(example, Size(80, 80), out, p); }, Error::StsOutOfRange, "basis");

    ptm::synthesizePTM(example, Size(30, 30), out, smallParams(), map);
    expectCvError([&] { ptm::applySynthesisMap(Mat(), example, out); }, Error::StsBadArg, "map is empty");
    expectCvError([&] { ptm::applySynthesisMap(map, Mat(), out); }, Error::StsBadArg, "src is empty");
    Mat bad = map.clone();
    bad.at<Vec2f>(3, 4) = Vec2f(40.0f, 0.0f);  // one past the example's last column
    expectCvError([&] { ptm::applySynthesisMap(bad, example, out); }, Error::StsOutOfRange, "map(3, 4)");
    bad.at<Vec2f>(3, 4) = Vec2f(1.5f, 0.0f);
    expectCvError([&] { ptm::applySynthesisMap(bad, example, out); }, Error::StsOutOfRange, "integral");
    expectCvError([&] { ptm::applySynthesisMap(map, Mat(40, 40, CV_64FC1, Scalar(1)), out); }, Error::StsError,
                  "CV_8U");
    Mat map32s;
    map.convertTo(map32s, CV_32SC2);
    expectCvError([&] { ptm::applySynthesisMap(map32s, example, out); }, Error::StsError, "CV_32FC2");
}

}  // namespace
}  // namespace opencv_test

namespace opencv_test {
namespace {

// What users keep is the file: a synthesis from an LRGB fit of a real capture (through a
// non-continuous ROI), written and read back, relights like the PTM in memory.
TEST(Ptm_Synthesis, real_fit_roi_synthesis_file_relights_like_memory) {
    PTM_REQUIRE_DATA(chromeMask, "captures/chrome/chrome.mask.png");
    PTM_REQUIRE_DATA(rockDir, "captures/rock");
    const std::vector<Mat> chrome = readCapture("chrome"), rock = readCapture("rock");
    for (int i = 0; i < 12; ++i)
        ASSERT_FALSE(chrome[std::size_t(i)].empty() || rock[std::size_t(i)].empty()) << "image " << i;
    Mat lights;
    ptm::estimateLightsFromSphere(chrome, imread(chromeMask, IMREAD_GRAYSCALE), lights);
    Mat coeffs;
    ptm::fitPTM(rock, lights, coeffs, ptm::PTM_LRGB);
    const Mat roi = coeffs(Rect(160, 90, 192, 160));
    ASSERT_FALSE(roi.isContinuous());
    ptm::SynthesisParams params;
    params.seed = 3;
    Mat synth;
    ptm::synthesizePTM(roi, Size(256, 192), synth, params);
    TempDir dir("realsynth");
    ptm::writePTM(dir.file("synth.ptm"), synth);
    const Mat back = ptm::readPTM(dir.file("synth.ptm"));
    ASSERT_EQ(back.size(), synth.size());
    // Synthesis hands LRGB out in the bounded split (colour peak 1, as fits are), so the file's
    // steps are small for every pixel, and the raw writer clips a coefficient only where the
    // clipped amount times the pixel's colour stays within one step: every value within 3 levels.
    // (When the range choice judged the total alone, a few bright outliers were clipped: 5 of
    // 442368 values over 3 levels, worst 6; with the canonical split, 2.6%, worst 86.)
    double worst = 0;
    std::size_t over = 0, values = 0;
    for (int i : {0, 4, 9}) {
        Mat a, b, d;
        ptm::relight(synth, Vec3f(lights.ptr<float>(i)), a);
        ptm::relight(back, Vec3f(lights.ptr<float>(i)), b);
        absdiff(a, b, d);
        worst = std::max(worst, cv::norm(d, NORM_INF));
        over += std::size_t(countNonZero(d.reshape(1) > 3));
        values += d.total() * 3;
    }
    std::printf("synthesis from a real LRGB fit, file vs memory: %zu of %zu values over 3 levels, worst %.0f\n", over,
                values, worst);
    EXPECT_EQ(over, 0u);
    EXPECT_LE(worst, 3.0);
}

}  // namespace
}  // namespace opencv_test
