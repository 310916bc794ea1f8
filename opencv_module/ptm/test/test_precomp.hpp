// SPDX-License-Identifier: Apache-2.0
// Shared by the module's tests (contrib style: test_precomp.hpp + test_*.cpp). Inside an OpenCV
// source build they run on OpenCV's ts (its own GoogleTest copy); standalone on GoogleTest.
#pragma once

#ifdef CV_PTM_WITH_OPENCV_TS
#include "opencv2/ts.hpp"
#else
#include <gtest/gtest.h>
#endif

#include <cstdlib>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "opencv2/core.hpp"
#include "opencv2/imgcodecs.hpp"
#include "opencv2/imgproc.hpp"
#include "opencv2/ptm.hpp"
#include "../misc/synthetic_ptm.hpp"

namespace opencv_test {

using namespace cv;
// Tests also include core headers (namespace ::ptm): "ptm::" means the module here.
namespace ptm = cv::ptm;

/// The shared real data folder: $PTMKIT_TEST_DATA, else the one CMake found.
inline std::string ptmDataRoot() {
    if (const char* env = std::getenv("PTMKIT_TEST_DATA"); env && *env) return env;
#ifdef PTMKIT_TEST_DATA_DEFAULT
    return PTMKIT_TEST_DATA_DEFAULT;
#else
    return {};
#endif
}

/// Full path of a data file, or "" when absent.
inline std::string ptmDataPath(const std::string& relative) {
    const std::string root = ptmDataRoot();
    if (root.empty()) return {};
    const std::filesystem::path p = std::filesystem::path(root) / relative;
    return std::filesystem::exists(p) ? p.string() : std::string();
}

/// True when PTMKIT_REQUIRE_DATA=1 (CI): missing data fails a test instead of skipping it.
inline bool ptmDataRequired() {
    const char* env = std::getenv("PTMKIT_REQUIRE_DATA");
    return env && std::string(env) == "1";
}

inline std::string ptmMissingDataMessage(const std::string& relative) {
    return "real test data '" + relative +
           "' not found: set PTMKIT_TEST_DATA to the shared data folder (e.g. ../shared/data)";
}

/// Skips the running test with `message` (OpenCV's ts has no GTEST_SKIP: it reports a thrown
/// SkipTestException as a skipped test).
#ifdef CV_PTM_WITH_OPENCV_TS
#define PTM_SKIP_TEST(message) throw ::cvtest::SkipTestException(message)
#else
#define PTM_SKIP_TEST(message) GTEST_SKIP() << (message)
#endif

/// Declares `var` = path of a data file, or skips the test visibly (fails it under PTMKIT_REQUIRE_DATA=1).
#define PTM_REQUIRE_DATA(var, relative)                                                         \
    const std::string var = ::opencv_test::ptmDataPath(relative);                               \
    if (!var.empty()) {                                                                         \
    } else if (::opencv_test::ptmDataRequired())                                                \
        FAIL() << ::opencv_test::ptmMissingDataMessage(relative) << " (PTMKIT_REQUIRE_DATA=1)"; \
    else                                                                                        \
        PTM_SKIP_TEST(::opencv_test::ptmMissingDataMessage(relative))

/// The 12 photos <name>.0.png .. <name>.11.png of a shared capture (empty Mats where missing).
inline std::vector<Mat> readCapture(const std::string& name) {
    std::vector<Mat> photos;
    for (int i = 0; i < 12; ++i)
        photos.push_back(
            imread(ptmDataPath("captures/" + name + "/" + name + "." + std::to_string(i) + ".png"), IMREAD_COLOR));
    return photos;
}

/// A fresh folder under the system temp dir, removed by the destructor.
struct TempDir {
    std::filesystem::path path;
    explicit TempDir(const std::string& name) {
        const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
        path = std::filesystem::temp_directory_path() /
               ("opencv-ptm-" + name + "-" + (info ? std::string(info->name()) : std::string()) + "-" +
                std::to_string(std::random_device{}()));
        std::filesystem::remove_all(path);
        std::filesystem::create_directories(path);
    }
    ~TempDir() {
        std::error_code ec;
        std::filesystem::remove_all(path, ec);
    }
    std::string file(const std::string& name) const { return (path / name).string(); }
};

using ptm::synthetic::syntheticCoeffs;
using ptm::synthetic::testLights;

/// Expects `fn` to throw cv::Exception whose code is `code` and whose message contains `needle`.
template <class F>
void expectCvError(F&& fn, int code, const std::string& needle) {
    try {
        fn();
        ADD_FAILURE() << "expected cv::Exception containing '" << needle << "'";
    } catch (const cv::Exception& e) {
        EXPECT_EQ(e.code, code) << e.what();
        EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
}

/// Largest absolute difference of two Mats of the same type (any channel count).
inline double maxAbsDiff(const Mat& a, const Mat& b) {
    CV_Assert(a.size() == b.size() && a.type() == b.type());
    return cv::norm(a.reshape(1), b.reshape(1), NORM_INF);
}

}  // namespace opencv_test
