// SPDX-License-Identifier: Apache-2.0
// The real HP file tablet1.ptm (JPEG_LRGB 512x512 with ranks, prediction and inversion).
#include <gtest/gtest.h>

#include <cmath>
#include <utility>

#include "fixtures.hpp"
#include "ptm/format.hpp"
#include "ptm_test/test_data.hpp"

using namespace ptm;

namespace {

// Mean of plane q over the box [x0, x1) x [y0, y1) (y = 0 the top row).
double boxMean(const Ptm& p, int q, int x0, int x1, int y0, int y1) {
    double sum = 0;
    for (int y = y0; y < y1; ++y)
        for (int x = x0; x < x1; ++x) sum += p.at(q, x, y);
    return sum / double((x1 - x0) * (y1 - y0));
}

// The tablet is the bright object on a dark background.
bool onTablet(const Ptm& p, int x, int y) { return p.at(6, x, y) + p.at(7, x, y) + p.at(8, x, y) > 0.9f; }

// Mean of plane q over the `depth` tablet pixels nearest to the rim, walking inwards from
// one image side along the middle half of the rows (dx = +1 from the left, -1 from the
// right) or columns (transposed = true: from the top with dx = +1, from the bottom with -1).
double rimMean(const Ptm& p, int q, int dx, bool transposed, int depth = 24) {
    const int n = transposed ? p.width() : p.height(), len = transposed ? p.height() : p.width();
    double sum = 0;
    int count = 0;
    for (int line = n / 4; line < 3 * n / 4; ++line) {
        int pos = dx > 0 ? 0 : len - 1;
        const auto at = [&](int along) { return transposed ? std::pair{line, along} : std::pair{along, line}; };
        while (pos >= 0 && pos < len && !onTablet(p, at(pos).first, at(pos).second)) pos += dx;
        for (int d = 0; d < depth && pos >= 0 && pos < len; ++d, pos += dx) {
            sum += p.at(q, at(pos).first, at(pos).second);
            ++count;
        }
    }
    return count ? sum / count : 0.0;
}

double meanAbsDiff(const Ptm& a, const Ptm& b, int q) {
    double sum = 0;
    for (std::size_t k = 0; k < a.pixelCount(); ++k) sum += std::abs(double(a.plane(q)[k]) - b.plane(q)[k]);
    return sum / double(a.pixelCount());
}

}  // namespace

TEST(Tablet, HeaderFields) {
    PTMKIT_REQUIRE_DATA(path, "ptm/tablet1.ptm");
    const PtmHeader h = readPtmHeader(path);
    EXPECT_EQ(h.info.version, "PTM_1.2");
    EXPECT_EQ(h.info.format, FileFormat::JpegLrgb);
    EXPECT_EQ(h.width, 512);
    EXPECT_EQ(h.height, 512);
    EXPECT_EQ(h.info.jpegQuality, 95);
    EXPECT_EQ(h.info.scale, (std::array<float, 6>{2, 2, 2, 2, 2, 2}));
    EXPECT_EQ(h.info.bias, (std::array<int, 6>{160, 160, 160, 127, 127, 0}));
    EXPECT_EQ(h.order, (std::vector<int>{4, 8, 3, 0, 1, 7, 5, 2, 6}));
    EXPECT_EQ(h.reference, (std::vector<int>{-1, 5, -1, -1, -1, 0, 7, -1, 7}));
    EXPECT_EQ(h.transform, (std::vector<int>{0, 1, 0, 0, 0, 1, 0, 0, 0}));
    EXPECT_EQ(h.sideSize, std::vector<int>(9, 0));
    EXPECT_EQ(h.info.headerBytes, 283u);
    EXPECT_EQ(h.info.fileBytes, 731153u);
}

TEST(Tablet, DecodesUprightWithUToTheRightAndVToTheTop) {
    PTMKIT_REQUIRE_DATA(path, "ptm/tablet1.ptm");
    const Ptm p = readPtm(path);
    ASSERT_EQ(p.width(), 512);
    ASSERT_EQ(p.kind(), PtmFormat::Lrgb);
    // The tablet is convex: its left rim faces left (brighter for lights at -u, so a3 < 0), its
    // right rim faces right (a3 > 0); the top rim faces up (a4 > 0), the bottom rim down.
    const double left = rimMean(p, 3, +1, false), right = rimMean(p, 3, -1, false);
    const double top = rimMean(p, 4, +1, true), bottom = rimMean(p, 4, -1, true);
    // Measured: a3 -0.42 / +0.48, a4 +0.47 / -0.42.
    EXPECT_LT(left, -0.25) << "a3 on the left rim";
    EXPECT_GT(right, 0.25) << "a3 on the right rim";
    EXPECT_GT(top, 0.25) << "a4 on the top rim";
    EXPECT_LT(bottom, -0.25) << "a4 on the bottom rim";
    // The rim sign is not noise: the tablet's middle has |a3| well below the rims'.
    EXPECT_LT(std::abs(boxMean(p, 3, 192, 320, 192, 320)), std::min(-left, right));
    // Float units: colour in [0, 1]; a fully lit pixel has L(0, 0) = a5 of order 1.
    for (int q = 6; q < 9; ++q)
        for (std::size_t k = 0; k < p.pixelCount(); ++k) ASSERT_TRUE(p.plane(q)[k] >= 0 && p.plane(q)[k] <= 1);
    EXPECT_GT(boxMean(p, 5, 192, 320, 192, 320), 0.3);
    EXPECT_LT(boxMean(p, 5, 192, 320, 192, 320), 2.0);
}

TEST(Tablet, DecodingDoesNotDependOnTheThreadCount) {
    PTMKIT_REQUIRE_DATA(path, "ptm/tablet1.ptm");
    Exec one;
    one.threads = 1;
    EXPECT_EQ(readPtm(path, one).data(), readPtm(path).data());
}

TEST(Tablet, RoundTripsThroughLrgbAndJpegLrgb) {
    PTMKIT_REQUIRE_DATA(path, "ptm/tablet1.ptm");
    const Ptm p = readPtm(path);

    const Ptm lrgb = decodePtm(encodePtm(p));
    EXPECT_EQ(lrgb.file.format, FileFormat::Lrgb);
    for (int q = 0; q < 9; ++q) {
        const double halfStep = 0.5 * (q < 6 ? lrgb.file.scale[q] : 1.0f) / 255.0;
        for (std::size_t k = 0; k < p.pixelCount(); ++k)
            ASSERT_LE(std::abs(double(lrgb.plane(q)[k]) - p.plane(q)[k]), halfStep * 1.001) << q << " " << k;
    }

    WriteParams o;
    o.format = FileFormat::JpegLrgb;
    o.jpegQuality = 95;
    const Ptm jpeg = decodePtm(encodePtm(p, o));
    EXPECT_EQ(jpeg.file.format, FileFormat::JpegLrgb);
    // Stated tolerance: mean error below one quantisation step of each plane.
    for (int q = 0; q < 9; ++q) {
        const double step = (q < 6 ? jpeg.file.scale[q] : 1.0f) / 255.0;
        EXPECT_LT(meanAbsDiff(p, jpeg, q), step) << "plane " << q;
    }
}
