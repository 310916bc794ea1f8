// SPDX-License-Identifier: Apache-2.0
// The JPEG_LRGB writer's promises beside fidelity (tests/fit Captures.JpegLrgb*): the file is no
// larger than every plane coded alone at the nominal quality, its bytes do not depend on how the
// work was scheduled, and a failed write leaves the previous file as it was.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <thread>

#include "ptm_test/temp_dir.hpp"
#include "ptm_test/test_data.hpp"
#include "format/codec.hpp"
#include "ptm/file_io.hpp"
#include "ptm/format.hpp"
#include "ptm_test/synthetic.hpp"

using namespace ptm;

namespace {

WriteParams jpegOptions(int quality) {
    WriteParams o;
    o.format = FileFormat::JpegLrgb;
    o.jpegQuality = quality;
    return o;
}

// The bytes of the file with every plane coded alone with the standard table at `quality` (the
// writer's budget), with the writer's own scales and biases.
std::size_t uniformFileBytes(const Ptm& p, int quality) {
    const std::array<detail::ScaleBias, 6> sb = detail::chooseAll(p, quality);
    std::size_t bytes = 0;
    std::vector<std::uint8_t> plane(p.pixelCount());
    for (int q = 0; q < p.planes(); ++q) {
        detail::planeToBytes(p, q, detail::planeScaleBias(p.kind(), q, sb), plane.data(), {0, 1});
        bytes += detail::encodeGrayJpeg(plane.data(), p.width(), p.height(), quality).size();
    }
    return bytes;
}

// The planes' bytes of the file (streams and side information; the header lines aside).
std::size_t planeBytes(const Ptm& p, int quality) {
    const detail::JpegPlaneSet set = detail::encodeJpegPlanes(p, detail::chooseAll(p, quality), quality);
    std::size_t bytes = 0;
    for (std::size_t i = 0; i < set.streams.size(); ++i) bytes += set.streams[i].size() + set.side[i].size();
    return bytes;
}

void expectNoLargerThanUniform(const Ptm& p, const char* what) {
    for (const int quality : {75, 90}) {
        const std::size_t file = planeBytes(p, quality), uniform = uniformFileBytes(p, quality);
        std::printf("%s q%d: planes %zu bytes, planes alone at q%d %zu bytes (%.3f)\n", what, quality, file, quality,
                    uniform, double(file) / double(uniform));
        EXPECT_LE(file, uniform) << what << " quality " << quality;
    }
}

// The writer's range search (from the tails of the order, exact sums only where its model cannot
// decide) chooses every coefficient's scale and bias exactly as the whole sort with exact sums at
// every candidate, at two qualities.
void expectRangesOfTheFullSort(const Ptm& p, const char* what) {
    for (const int quality : {90, 75}) {
        const std::array<detail::ScaleBias, 6> fast = detail::chooseAll(p, quality),
                                               reference = detail::chooseAll(p, quality, detail::RangeSearch::FullSort);
        for (std::size_t i = 0; i < 6; ++i) {
            EXPECT_EQ(fast[i].scale, reference[i].scale) << what << " quality " << quality << " coefficient " << i;
            EXPECT_EQ(fast[i].bias, reference[i].bias) << what << " quality " << quality << " coefficient " << i;
        }
    }
}

// p tiled out to side x side by mirroring: each value repeated, as a synthesis or a padded scan holds them.
Ptm mirrored(const Ptm& p, int side) {
    Ptm out(side, side, p.kind());
    const auto fold = [](int i, int n) { return i % (2 * n) < n ? i % (2 * n) : 2 * n - 1 - i % (2 * n); };
    for (int c = 0; c < p.planes(); ++c)
        for (int y = 0; y < side; ++y)
            for (int x = 0; x < side; ++x) out.at(c, x, y) = p.at(c, fold(x, p.width()), fold(y, p.height()));
    return out;
}

}  // namespace

TEST(JpegWrite, RangeSearchChoosesAsTheFullSort) {
    expectRangesOfTheFullSort(::ptm::test::bumpyPtm(256, 192, 3), "bumpy 256x192");
    expectRangesOfTheFullSort(::ptm::test::smoothPtm(1024, 512, PtmFormat::Lrgb, 2), "smooth 1024x512");
    // Outliers at both ends of every coefficient, black pixels (weight 0, clipped freely) and a
    // coefficient that is 0 on half the image: the tails and the rounding model's hard cases.
    Ptm odd = ::ptm::test::bumpyPtm(320, 240, 7);
    for (int y = 0; y < odd.height(); ++y)
        for (int x = 0; x < odd.width(); ++x) {
            if (x < odd.width() / 2) odd.at(2, x, y) = 0.0f;
            if ((x * 7 + y * 13) % 97 == 0)
                for (int c = 6; c < 9; ++c) odd.at(c, x, y) = 0.0f;
            if ((x * 31 + y * 17) % 1013 == 0)
                for (int c = 0; c < 6; ++c) odd.at(c, x, y) = (x + y) % 2 ? 3.0f : -2.5f;
        }
    expectRangesOfTheFullSort(odd, "bumpy 320x240 with outliers, black pixels and zeros");
    // Read back from a file: its scale and bias are candidates, and its values lie on their grid.
    expectRangesOfTheFullSort(decodePtm(encodePtm(odd, WriteParams{})), "the same as a raw file");
    expectRangesOfTheFullSort(decodePtm(encodePtm(odd, jpegOptions(90))), "the same as a JPEG file");
}

TEST(JpegWrite, TabletRangeSearchChoosesAsTheFullSort) {
    PTMKIT_REQUIRE_DATA(path, "ptm/tablet1.ptm");
    const Ptm tablet = readPtm(path);
    expectRangesOfTheFullSort(tablet, "tablet1.ptm");
    expectRangesOfTheFullSort(mirrored(tablet, 1024), "tablet1.ptm mirrored to 1024x1024");
    expectRangesOfTheFullSort(decodePtm(encodePtm(tablet, jpegOptions(90))), "tablet1.ptm as JPEG_LRGB");
}

TEST(JpegWrite, FileIsNoLargerThanThePlanesAloneAtTheNominalQuality) {
    expectNoLargerThanUniform(::ptm::test::bumpyPtm(256, 192, 3), "bumpy 256x192");
    expectNoLargerThanUniform(::ptm::test::smoothPtm(1024, 512, PtmFormat::Lrgb, 2), "smooth 1024x512");  // sampled
}

TEST(JpegWrite, TabletFileIsNoLargerThanThePlanesAloneAtTheNominalQuality) {
    PTMKIT_REQUIRE_DATA(path, "ptm/tablet1.ptm");
    expectNoLargerThanUniform(readPtm(path), "tablet1.ptm");
}

TEST(JpegWrite, BytesDoNotDependOnScheduling) {
    // Several writers at once leave the shared pool busy, so each runs its planes on its own
    // thread in another order: the bytes must be those of a lone writer.
    const Ptm p = ::ptm::test::bumpyPtm(512, 256, 5);
    const std::vector<std::uint8_t> alone = encodePtm(p, jpegOptions(90));
    std::vector<std::vector<std::uint8_t>> together(4);
    std::vector<std::thread> writers;
    for (auto& out : together) writers.emplace_back([&] { out = encodePtm(p, jpegOptions(90)); });
    for (auto& t : writers) t.join();
    for (const auto& out : together) EXPECT_EQ(out, alone);
}

TEST(JpegWrite, AFailedWriteLeavesThePreviousFile) {
    const ::ptm::test::TempDir dir("ptmkit-jpeg-write-");
    const std::string path = (dir.path / "out.ptm").string();
    writePtm(path, ::ptm::test::bumpyPtm(64, 32, 1), jpegOptions(90));
    const std::vector<std::uint8_t> before = readFileBytes(path);
    Ptm bad = ::ptm::test::bumpyPtm(64, 32, 2);
    bad.plane(3)[100] = std::nanf("");
    EXPECT_THROW(writePtm(path, bad, jpegOptions(90)), Error);
    EXPECT_EQ(readFileBytes(path), before);
    std::size_t files = 0;
    for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(dir.path)) ++files;
    EXPECT_EQ(files, 1u) << "a temporary file was left behind";
}
