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

}  // namespace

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
