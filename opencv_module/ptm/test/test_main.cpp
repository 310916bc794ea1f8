// SPDX-License-Identifier: Apache-2.0
// Test runner. Inside an OpenCV source build the module's tests link opencv_ts (CV_TEST_MAIN;
// CMakeLists.txt defines CV_PTM_WITH_OPENCV_TS there); standalone they use GoogleTest directly.
#ifdef CV_PTM_WITH_OPENCV_TS
#include "opencv2/ts.hpp"
CV_TEST_MAIN("ptm")
#else
#include <gtest/gtest.h>

int main(int argc, char** argv) {
    ::testing::InitGoogleTest(&argc, argv);
    return RUN_ALL_TESTS();
}
#endif
