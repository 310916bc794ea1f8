// SPDX-License-Identifier: Apache-2.0
// Coefficient EXR/TIFF writers and readers agree: random and extreme coefficient arrays through
// savePtm either are refused (naming plane, channel and pixel, leaving no file) or read back
// exactly (float channels), and `ptmkit info` on the file succeeds with finite statistics.
// The core's writers are held to the same rule in tests/format/test_writers_agree.cpp.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <random>
#include <string>

#include "inputs.hpp"
#include "oiio_module.hpp"
#include "ptm/coeff_image.hpp"
#include "ptm/error.hpp"
#include "ptm_test/temp_dir.hpp"

namespace fs = std::filesystem;

namespace {

// Runs the built tool; returns its exit status and its output.
int runTool(const std::string& arguments, std::string& output) {
    std::string command = PTMKIT_TOOL;
    command.append(" ").append(arguments).append(" 2>&1");
    FILE* pipe = ::popen(command.c_str(), "r");
    if (!pipe) return -1;
    char buffer[4096];
    output.clear();
    while (std::size_t n = std::fread(buffer, 1, sizeof buffer, pipe)) output.append(buffer, n);
    return ::pclose(pipe);
}

}  // namespace

TEST(CoefficientFiles, RefuseOrReadBackExactlyAndInfoHasFiniteStatistics) {
    try {
        ptmkit::oiio::readImage("/nonexistent.exr");
    } catch (const std::exception& e) {
        if (std::string(e.what()).find("bridge") != std::string::npos) GTEST_SKIP() << e.what();
    }
    const ::ptm::test::TempDir dir("coefficient_files");
    const float bad[] = {std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity(),
                         -std::numeric_limits<float>::infinity()};
    int cases = 0, refused = 0, written = 0, infoRuns = 0;
    for (const unsigned seed : {1u, 2u, 3u}) {
        std::mt19937 rng(seed);
        std::uniform_real_distribution<float> u(-1.0f, 1.0f);
        for (const float magnitude : {1e-6f, 1.0f, 1e8f, 1e25f, 1e30f})
            for (const ptm::PtmFormat kind : {ptm::PtmFormat::Rgb, ptm::PtmFormat::Lrgb})
                for (const char* ext : {"exr", "tif"}) {
                    ptm::Ptm p(5, 3, kind);
                    for (float& v : p.data()) v = magnitude * u(rng);
                    int plane = -1;
                    std::size_t pixel = 0;
                    if (rng() % 3 == 0) {
                        plane = int(rng() % unsigned(p.planes())), pixel = rng() % p.pixelCount();
                        p.plane(plane)[pixel] = bad[rng() % 3];
                    }
                    const fs::path path = (dir.path / std::to_string(cases++)).replace_extension(ext);
                    SCOPED_TRACE(path.string() + " magnitude " + std::to_string(magnitude));
                    try {
                        ptmkit::savePtm(path.string(), p);
                    } catch (const ptm::Error& e) {
                        const std::string what = e.what();
                        ASSERT_GE(plane, 0) << what;
                        EXPECT_NE(what.find("plane " + std::to_string(plane) + " (channel " +
                                            ptm::coeffChannelNames(kind)[std::size_t(plane)] + ")"),
                                  std::string::npos)
                            << what;
                        EXPECT_NE(
                            what.find("pixel (" + std::to_string(pixel % 5) + ", " + std::to_string(pixel / 5) + ")"),
                            std::string::npos)
                            << what;
                        EXPECT_FALSE(fs::exists(path));
                        ++refused;
                        continue;
                    }
                    ASSERT_LT(plane, 0) << "a non-finite value was written";
                    ++written;
                    const ptm::Ptm back =
                        ptmkit::fromCoefficientImage(ptmkit::oiio::readImage(path.string()), path.string());
                    ASSERT_EQ(back.kind(), kind);
                    ASSERT_EQ(back.data().size(), p.data().size());
                    for (std::size_t k = 0; k < p.data().size(); ++k) EXPECT_EQ(back.data()[k], p.data()[k]) << k;
                    // The tool starts slowly (it loads OpenImageIO): `info` on the largest values of the first seed.
                    if (seed != 1 || magnitude != 1e30f) continue;
                    std::string output;
                    ++infoRuns;
                    EXPECT_EQ(runTool("info --json " + path.string(), output), 0) << output;
                    EXPECT_NE(output.find("\"planes\""), std::string::npos) << output;
                    EXPECT_EQ(output.find("null"), std::string::npos) << output;
                    EXPECT_EQ(output.find("inf"), std::string::npos) << output;
                }
    }
    // Both outcomes were exercised.
    EXPECT_GT(refused, 0);
    EXPECT_GT(written, 0);
    EXPECT_GT(infoRuns, 0);
}
