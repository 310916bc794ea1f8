// SPDX-License-Identifier: Apache-2.0
// JPEG_LRGB / JPEG_RGB reading on synthetic files: ranks, prediction with and without
// inversion, 8-bit wrap, side information, stream order, and every JPEG rejection rule.
#include <gtest/gtest.h>

#include "fixtures.hpp"
#include "ptm/error.hpp"

using namespace ptm;
using namespace ptm::test;

namespace {

constexpr int W = 16, H = 16;

// Value of file raster byte k of a plane as the Ptm holds it (rows flipped to top-first).
float ptmValue(const Ptm& p, int plane, std::size_t k) {
    const int x = int(k % W), fileRow = int(k / W);
    return p.at(plane, x, H - 1 - fileRow);
}

void expectPlaneEquals(const Ptm& p, int plane, const Bytes& raster) {
    for (std::size_t k = 0; k < raster.size(); ++k)
        ASSERT_EQ(ptmValue(p, plane, k), unit(raster[k])) << "plane " << plane << " pixel " << k;
}

Bytes sideRecord(std::uint32_t index, std::uint8_t value) {
    return {std::uint8_t(index >> 24), std::uint8_t(index >> 16), std::uint8_t(index >> 8), std::uint8_t(index), value};
}

std::string errorOf(const Bytes& file) {
    try {
        decodePtm(file, "j.ptm");
    } catch (const Error& e) {
        EXPECT_EQ(e.file(), "j.ptm");
        return e.what();
    }
    return "no error";
}

JpegSpec independentPlanes(int n = 9) {
    JpegSpec s;
    for (int i = 0; i < n; ++i) s.stored.push_back(blockPlane(W, H, i));
    return s;
}

}  // namespace

TEST(Jpeg, BlockPlanesAreLosslessAtQuality100) {
    // The premise of the exact checks below.
    const Bytes plane = blockPlane(W, H, 3);
    const Bytes stream = detail::encodeGrayJpeg(plane.data(), W, H, 100);
    Bytes back(plane.size());
    detail::decodeGrayJpeg(stream, W, H, back.data(), "x", "plane");
    EXPECT_EQ(back, plane);
}

TEST(Jpeg, ReadsIndependentPlanesFlippedToTopFirst) {
    const JpegSpec s = independentPlanes();
    const Ptm p = decodePtm(jpegFile(s));
    EXPECT_EQ(p.kind(), PtmFormat::Lrgb);
    EXPECT_EQ(p.file.format, FileFormat::JpegLrgb);
    EXPECT_EQ(p.file.jpegQuality, 100);
    for (int i = 0; i < 9; ++i) expectPlaneEquals(p, i, s.stored[i]);
}

TEST(Jpeg, PredictionFollowsRanksWithAndWithoutInversionAndWraps) {
    // Targets: what the planes must decode to. Plane 2 predicts from 7 (inverted), 7 from 4,
    // 4 from 0 (inverted); ranks are not the plane order.
    std::vector<Bytes> target;
    for (int i = 0; i < 9; ++i) target.push_back(blockPlane(W, H, i));
    JpegSpec s;
    s.order = {1, 5, 8, 0, 4, 2, 3, 7, 6};  // plane i decoded at rank order[i]
    s.reference = {-1, -1, 7, -1, 0, -1, -1, 4, -1};
    s.transform = {0, 0, 1, 0, 1, 0, 0, 0, 0};
    bool wrapped = false;
    for (int i = 0; i < 9; ++i) {
        Bytes stored = target[i];
        if (const int r = s.reference[i]; r >= 0)
            for (std::size_t k = 0; k < stored.size(); ++k) {
                const int ref = s.transform[i] ? 255 - target[r][k] : target[r][k];
                const int residual = target[i][k] - ref + 128;
                wrapped |= residual < 0 || residual > 255;
                stored[k] = std::uint8_t(residual);  // stored + ref - 128 wraps back to the target
            }
        s.stored.push_back(stored);
    }
    ASSERT_TRUE(wrapped) << "the fixture should exercise the 8-bit wrap";
    const Ptm p = decodePtm(jpegFile(s));
    for (int i = 0; i < 9; ++i) expectPlaneEquals(p, i, target[i]);
}

TEST(Jpeg, SideInformationReplacesPixelsAfterPredictionAndIgnoresOutOfRangeIndices) {
    JpegSpec s = independentPlanes();
    s.reference = {-1, 0, -1, -1, -1, -1, -1, -1, -1};
    s.order = {0, 1, 2, 3, 4, 5, 6, 7, 8};
    s.side.assign(9, {});
    s.side[1] = concat(concat(sideRecord(0, 200), sideRecord(W * H - 1, 7)), sideRecord(W * H, 99));
    s.side[0] = sideRecord(5, 1);  // changes plane 0 before plane 1 predicts from it
    Bytes ref = s.stored[0];
    ref[5] = 1;
    const Ptm p = decodePtm(jpegFile(s));
    EXPECT_EQ(ptmValue(p, 0, 5), unit(1));
    // Raster index 0 is the bottom-left pixel, the last index the top-right one.
    EXPECT_EQ(p.at(1, 0, H - 1), unit(200));
    EXPECT_EQ(p.at(1, W - 1, 0), unit(7));
    for (std::size_t k = 1; k + 1 < ref.size(); ++k)
        ASSERT_EQ(ptmValue(p, 1, k), unit(std::uint8_t(s.stored[1][k] + ref[k] - 128))) << k;
}

TEST(Jpeg, JpegRgbReadsEighteenStreamsAsRThenGThenB) {
    JpegSpec s = independentPlanes(18);
    s.format = "PTM_FORMAT_JPEG_RGB";
    const Ptm p = decodePtm(jpegFile(s));
    EXPECT_EQ(p.kind(), PtmFormat::Rgb);
    for (int c = 0; c < 3; ++c)
        for (int i = 0; i < 6; ++i) expectPlaneEquals(p, rgbCoeffPlane(c, i), s.stored[std::size_t(6 * c + i)]);
}

TEST(Jpeg, ScaleAndBiasApplyToCoefficientPlanesOnly) {
    const JpegSpec s = independentPlanes();
    Bytes file = jpegFile(s);
    const std::string from = "1 1 1 1 1 1\n0 0 0 0 0 0\n", to = "2 2 2 2 2 0.5\n9 9 9 9 9 100\n";
    std::string text(file.begin(), file.end());
    text.replace(text.find(from), from.size(), to);
    const Ptm p = decodePtm(bytesOf(text));
    EXPECT_EQ(ptmValue(p, 5, 3), units::coeffFromByte(s.stored[5][3], 0.5f, 100));
    EXPECT_EQ(ptmValue(p, 6, 3), units::colourFromByte(s.stored[6][3]));
}

namespace {
// A valid JPEG file with one header line replaced (lines after the bias line: 0 quality,
// 1 transform, 2/3 motion, 4 order, 5 reference, 6 sizes, 7 side sizes).
Bytes withJpegLine(int line, const std::string& replacement) {
    const Bytes file = jpegFile(independentPlanes());
    std::string text(file.begin(), file.end());
    std::size_t pos = 0;
    for (int l = 0; l < 6 + line; ++l) pos = text.find('\n', pos) + 1;
    const std::size_t end = text.find('\n', pos);
    text.replace(pos, end - pos, replacement);
    return bytesOf(text);
}
std::string sizesLine(int delta) {
    const JpegSpec s = independentPlanes();
    std::string line;
    for (int i = 0; i < 9; ++i) {
        const int size = int(detail::encodeGrayJpeg(s.stored[i].data(), W, H, 100).size());
        line += std::to_string(i == 8 ? size + delta : size) + (i < 8 ? " " : "");
    }
    return line;
}
}  // namespace

TEST(JpegRejects, TransformsOtherThanNoneAndInversion) {
    EXPECT_NE(errorOf(withJpegLine(1, "0 0 2 0 0 0 0 0 0")).find("transform: plane 2 uses motion compensation"),
              std::string::npos);
    EXPECT_NE(errorOf(withJpegLine(1, "0 0 0 3 0 0 0 0 0")).find("plane 3 has transform 3"), std::string::npos);
    EXPECT_NE(errorOf(withJpegLine(1, "0 0 0 0 0 0 0 0")).find("transform: expected 9 numbers, found 8"),
              std::string::npos);
}

TEST(JpegRejects, OrderThatIsNotAPermutation) {
    EXPECT_NE(errorOf(withJpegLine(4, "0 1 2 3 4 5 6 7 7")).find("order: not a permutation of 0..8"),
              std::string::npos);
    EXPECT_NE(errorOf(withJpegLine(4, "0 1 2 3 4 5 6 7 9")).find("order: '9' is outside 0..8"), std::string::npos);
}

TEST(JpegRejects, ReferencesToPlanesOfEqualOrLaterRank) {
    EXPECT_NE(errorOf(withJpegLine(5, "-1 2 -1 -1 -1 -1 -1 -1 -1")).find("plane 1 (rank 1) refers to plane 2"),
              std::string::npos);
    EXPECT_NE(errorOf(withJpegLine(5, "-1 -1 -1 3 -1 -1 -1 -1 -1")).find("refers to plane 3 of rank 3"),
              std::string::npos);
    EXPECT_NE(errorOf(withJpegLine(5, "-1 -1 -1 -1 -1 -1 -1 -1 9")).find("reference: '9' is outside -1..8"),
              std::string::npos);
}

TEST(JpegRejects, BadSizes) {
    EXPECT_NE(errorOf(withJpegLine(6, "0 1 1 1 1 1 1 1 1")).find("plane 0 has size 0 (must be positive)"),
              std::string::npos);
    EXPECT_NE(errorOf(withJpegLine(6, "-5 1 1 1 1 1 1 1 1")).find("plane 0 has size -5"), std::string::npos);
    EXPECT_NE(errorOf(withJpegLine(7, "0 0 7 0 0 0 0 0 0"))
                  .find("plane 2 has 7 bytes (must be a non-negative "
                        "multiple of 5)"),
              std::string::npos);
    EXPECT_NE(errorOf(withJpegLine(7, "0 0 -5 0 0 0 0 0 0")).find("plane 2 has -5 bytes"), std::string::npos);
    EXPECT_NE(errorOf(withJpegLine(6, sizesLine(+1))).find("truncated payload"), std::string::npos);
    EXPECT_NE(errorOf(withJpegLine(7, "0 0 0 0 0 0 0 0 5")).find("truncated payload"), std::string::npos);
    EXPECT_NE(errorOf(withJpegLine(0, "95 1")).find("JPEG quality: expected 1 number, found 2"), std::string::npos);
}

TEST(JpegRejects, HugeDimensionsWithTinyStreamsBeforeAllocating) {
    std::string text = "PTM_1.2\nPTM_FORMAT_JPEG_LRGB\n65536 65536\n1 1 1 1 1 1\n0 0 0 0 0 0\n95\n";
    text += "0 0 0 0 0 0 0 0 0\n0 0 0 0 0 0 0 0 0\n0 0 0 0 0 0 0 0 0\n0 1 2 3 4 5 6 7 8\n";
    text += "-1 -1 -1 -1 -1 -1 -1 -1 -1\n10 10 10 10 10 10 10 10 10\n0 0 0 0 0 0 0 0 0\n";
    text += std::string(90, 'x');
    EXPECT_NE(errorOf(bytesOf(text)).find("10 bytes cannot hold a 65536x65536 JPEG plane"), std::string::npos);
}

TEST(JpegRejects, PlanesThatDecodeToTheWrongSize) {
    JpegSpec s = independentPlanes();
    Bytes file = jpegFile(s);
    // Re-declare the file as 16x8: the streams are still 16x16.
    std::string text(file.begin(), file.end());
    text.replace(text.find("\n16\n16\n"), 7, "\n16\n8\n");
    EXPECT_NE(errorOf(bytesOf(text)).find("JPEG plane 0: JPEG stream is 16x16, expected 16x8"), std::string::npos);
}

TEST(JpegRejects, StreamsWithMoreThanOneComponent) {
    // Rewrite plane 0's frame header (SOF0) to declare 3 components.
    JpegSpec s = independentPlanes();
    for (const Bytes& plane : s.stored) s.streams.push_back(detail::encodeGrayJpeg(plane.data(), W, H, 100));
    Bytes& st = s.streams[0];
    std::size_t sof = 0;
    while (!(st[sof] == 0xFF && st[sof + 1] == 0xC0)) ++sof;
    ASSERT_EQ(st[sof + 9], 1);  // Nf
    st[sof + 3] = 8 + 3 * 3;    // segment length
    st[sof + 9] = 3;
    const Bytes more = {2, 0x11, 0, 3, 0x11, 0};
    st.insert(st.begin() + std::ptrdiff_t(sof + 13), more.begin(), more.end());
    EXPECT_NE(errorOf(jpegFile(s)).find("JPEG plane 0: JPEG stream has 3 components (expected a grayscale plane)"),
              std::string::npos)
        << errorOf(jpegFile(s));
}

TEST(JpegRejects, CorruptStreams) {
    const Bytes good = jpegFile(independentPlanes());
    const PtmHeader h = parsePtmHeader(good);
    const std::size_t start = h.info.headerBytes + std::size_t(h.compressedSize[0]);  // plane 1
    {
        Bytes bad = good;
        bad[start] = 0x00;  // no SOI marker
        EXPECT_NE(errorOf(bad).find("JPEG plane 1: corrupt JPEG stream"), std::string::npos) << errorOf(bad);
    }
    {
        Bytes bad = good;  // garbage in the entropy-coded data: libjpeg's warning becomes an error
        const std::size_t end = start + std::size_t(h.compressedSize[1]);
        for (std::size_t k = end - 40; k < end - 2; ++k) bad[k] = 0xFF;
        EXPECT_NE(errorOf(bad).find("JPEG plane 1: corrupt JPEG stream"), std::string::npos) << errorOf(bad);
    }
}
