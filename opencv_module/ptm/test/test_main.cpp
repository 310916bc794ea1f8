// Test runner. Inside an OpenCV source build the module's tests link opencv_ts (CV_TEST_MAIN);
// standalone they use GoogleTest directly.
#ifdef __OPENCV_TESTS
#include "opencv2/ts.hpp"
CV_TEST_MAIN("ptm")
#else
#include <gtest/gtest.h>

int main(int argc, char** argv) {
    ::testing::InitGoogleTest(&argc, argv);
    return RUN_ALL_TESTS();
}
#endif
