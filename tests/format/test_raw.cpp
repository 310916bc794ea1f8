// SPDX-License-Identifier: Apache-2.0
// Uncompressed layouts (LRGB 1.2 blocks, 1.0/1.1 interleaved, RGB blocks), row flipping, float units.
#include <gtest/gtest.h>

#include <functional>

#include "fixtures.hpp"

using namespace ptm;
using namespace ptm::test;

namespace {

constexpr int W = 3, H = 2;

// Checks every plane value against the byte at offset(plane, x, fileRow) of the payload
// written by rawFile (byte k = k*7+3).
void expectLayout(const Ptm& p, const std::function<std::size_t(int, int, int)>& offset) {
    for (int q = 0; q < p.planes(); ++q)
        for (int fileRow = 0; fileRow < H; ++fileRow)
            for (int x = 0; x < W; ++x) {
                const std::uint8_t byte = std::uint8_t(offset(q, x, fileRow) * 7 + 3);
                ASSERT_EQ(p.at(q, x, H - 1 - fileRow), unit(byte)) << "plane " << q << " x " << x << " row " << fileRow;
            }
}

}  // namespace

TEST(Raw, Lrgb12IsACoefficientBlockThenAColourBlockStoredBottomUp) {
    const Ptm p = decodePtm(rawFile("PTM_FORMAT_LRGB", W, H, 9));
    EXPECT_EQ(p.kind(), PtmFormat::Lrgb);
    expectLayout(p, [](int q, int x, int row) {
        const std::size_t pixel = std::size_t(row) * W + x;
        return q < 6 ? pixel * 6 + q : std::size_t(6 * W * H) + pixel * 3 + (q - 6);
    });
}

TEST(Raw, Lrgb11And10AreInterleaved) {
    for (const char* version : {"PTM_1.1", "PTM_1.0"}) {
        SCOPED_TRACE(version);
        const Ptm p = decodePtm(rawFile("PTM_FORMAT_LRGB", W, H, 9, version));
        expectLayout(p, [](int q, int x, int row) { return (std::size_t(row) * W + x) * 9 + q; });
    }
}

TEST(Raw, RgbIsThreeBlocksOfSixCoefficients) {
    const Ptm p = decodePtm(rawFile("PTM_FORMAT_RGB", W, H, 18));
    EXPECT_EQ(p.kind(), PtmFormat::Rgb);
    EXPECT_EQ(p.file.format, FileFormat::Rgb);
    expectLayout(p, [](int q, int x, int row) {
        return std::size_t(q / 6) * 6 * W * H + (std::size_t(row) * W + x) * 6 + q % 6;
    });
}

TEST(Raw, RgbChannelsShareTheSixScalesAndBiases) {
    Bytes file = concat(bytesOf("PTM_1.2\nPTM_FORMAT_RGB\n1\n1\n1 2 3 4 5 6\n1 2 3 4 5 6\n"), Bytes(18, 200));
    const Ptm p = decodePtm(file);
    for (int c = 0; c < 3; ++c)
        for (int i = 0; i < 6; ++i)
            EXPECT_EQ(p.at(rgbCoeffPlane(c, i), 0, 0), units::coeffFromByte(200, float(i + 1), i + 1));
}

TEST(Raw, ThreadCountDoesNotChangeTheResult) {
    const Bytes file = rawFile("PTM_FORMAT_RGB", 67, 45, 18);
    Exec one, three;
    one.threads = 1;
    three.threads = 3;
    EXPECT_EQ(decodePtm(file, "x", one).data(), decodePtm(file, "x", three).data());
}
