// SPDX-License-Identifier: Apache-2.0
// photo_io::streamPhotos, the one photo stream of the tool, the samples and the tests: every row
// of every photo once and in order at any band height and thread count, an HSH fit through it
// the same bytes at every thread count and the same as the fit of the whole photos, and its
// errors (a differing photo, a failing consumer, cancellation).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "ptm/error.hpp"
#include "ptm/hsh_fit.hpp"
#include "ptm/photo_io.hpp"
#include "ptm_test/temp_dir.hpp"

namespace fs = std::filesystem;
using ptm::photo_io::PhotoStack;
using ptm::photo_io::streamPhotos;

namespace {

const fs::path& folder() {
    static const ::ptm::test::TempDir d("ptmkit_photo_stream_");
    return d.path;
}

// Photo i's sample at (x, y, channel c): distinct for every photo, row and column.
std::uint8_t pattern(int i, int x, int y, int c) { return std::uint8_t((i * 37 + x * 11 + y * 5 + c * 101) & 255); }

std::vector<std::string> writePhotos(const std::string& name, int count, int w, int h, int channels) {
    std::vector<std::string> paths;
    for (int i = 0; i < count; ++i) {
        const fs::path p = folder() / (name + std::to_string(i) + (channels == 1 ? ".pgm" : ".ppm"));
        std::ofstream f(p, std::ios::binary);
        f << (channels == 1 ? "P5\n" : "P6\n") << w << " " << h << "\n255\n";
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x)
                for (int c = 0; c < channels; ++c) f.put(char(pattern(i, x, y, c)));
        paths.push_back(p.string());
    }
    return paths;
}

TEST(PhotoStream, EveryRowOnceInOrderAtAnyBandHeightAndThreadCount) {
    const int w = 23, h = 41, n = 6;
    const auto paths = writePhotos("rows", n, w, h, 3);
    for (int threads : {1, 2, 3})
        for (int bandRows : {16, 5, 41, 100}) {
            PhotoStack stack(paths);
            EXPECT_EQ(stack.width(), w);
            EXPECT_EQ(stack.height(), h);
            EXPECT_EQ(stack.size(), std::size_t(n));
            ptm::Exec exec;
            exec.threads = threads;
            std::vector<double> fractions;
            exec.progress = [&](double f) { return fractions.push_back(f), true; };
            int next = 0;
            streamPhotos(
                stack, exec,
                [&](std::span<const ptm::ImageView> views, int y0) {
                    ASSERT_EQ(views.size(), std::size_t(n));
                    EXPECT_EQ(y0, next);
                    const int rows = views[0].height;
                    EXPECT_EQ(rows, std::min(bandRows, h - y0));
                    for (int i = 0; i < n; ++i)
                        for (int r = 0; r < rows; ++r) {
                            const auto* row = static_cast<const std::uint8_t*>(views[std::size_t(i)].data) +
                                              std::ptrdiff_t(r) * views[std::size_t(i)].stride();
                            for (int x = 0; x < w; ++x)
                                for (int c = 0; c < 3; ++c)
                                    ASSERT_EQ(row[x * 3 + c], pattern(i, x, y0 + r, c))
                                        << "photo " << i << " row " << y0 + r << ", " << threads << " threads";
                        }
                    next = y0 + rows;
                },
                bandRows);
            EXPECT_EQ(next, h) << threads << " threads, bands of " << bandRows;
            for (std::size_t k = 1; k < fractions.size(); ++k) EXPECT_GT(fractions[k], fractions[k - 1]);
            for (double f : fractions) EXPECT_TRUE(f > 0 && f <= 1);
        }
}

// A shaded, textured capture under 12 lights, written as PPM photos.
std::vector<std::string> writeCapture(int w, int h, std::vector<ptm::Vec3>& lights) {
    std::vector<std::string> paths;
    for (int i = 0; i < 12; ++i) {
        const double az = 2 * M_PI * i / 12, el = 0.35 + 0.5 * (i % 3) / 2.0;
        lights.push_back({float(std::cos(az) * std::cos(el)), float(std::sin(az) * std::cos(el)), float(std::sin(el))});
        const fs::path p = folder() / ("capture" + std::to_string(i) + ".ppm");
        std::ofstream f(p, std::ios::binary);
        f << "P6\n" << w << " " << h << "\n255\n";
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) {
                const double nx = 0.4 * std::sin(x * 0.3), ny = 0.4 * std::cos(y * 0.23), nz = 1.0;
                const double len = std::sqrt(nx * nx + ny * ny + nz * nz);
                const auto& l = lights.back();
                const double shade = std::max(0.0, (nx * l.x + ny * l.y + nz * l.z) / len);
                for (int c = 0; c < 3; ++c)
                    f.put(char(std::lround(std::min(255.0, 255 * shade * (0.5 + 0.15 * c + 0.1 * ((x + y) % 3))))));
            }
        paths.push_back(p.string());
    }
    return paths;
}

TEST(PhotoStream, HshFitThroughTheStreamIsTheSameAtEveryThreadCount) {
    const int w = 37, h = 29;
    std::vector<ptm::Vec3> lights;
    const auto paths = writeCapture(w, h, lights);
    std::vector<ptm::photo_io::Image> images;
    std::vector<ptm::ImageView> views;
    for (const auto& p : paths) images.push_back(ptm::photo_io::loadImage(p));
    for (const auto& im : images) views.push_back(im.view());
    ptm::HshFitParams whole;
    whole.exec.threads = 1;
    ptm::HshFitter reference(w, h, lights, whole);
    reference.addAll(views, 0);
    const std::vector<std::uint8_t> expected = reference.finishFile().bytes;
    for (int threads : {1, 2, 4}) {
        ptm::HshFitParams opt;
        opt.exec.threads = threads;
        ptm::HshFitter fitter(w, h, lights, opt);
        PhotoStack stack(paths);
        ptm::Exec exec;
        exec.threads = threads;
        streamPhotos(
            stack, exec, [&](std::span<const ptm::ImageView> band, int y0) { fitter.addAll(band, y0); }, 7);
        EXPECT_EQ(fitter.finishFile().bytes, expected) << threads << " threads";
    }
}

TEST(PhotoStream, ErrorsNameThePhotoAndStopTheStream) {
    auto paths = writePhotos("same", 3, 10, 8, 1);
    const auto other = writePhotos("other", 1, 10, 9, 1);
    auto mixed = paths;
    mixed.push_back(other[0]);
    try {
        PhotoStack stack(mixed);
        FAIL() << "a photo of another size was accepted";
    } catch (const ptm::Error& e) {
        EXPECT_NE(std::string(e.what()).find(other[0]), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("10x9"), std::string::npos) << e.what();
    }
    EXPECT_THROW(PhotoStack({}), ptm::Error);
    {
        PhotoStack stack(paths);
        int calls = 0;
        EXPECT_THROW(streamPhotos(
                         stack, {},
                         [&](std::span<const ptm::ImageView>, int) {
                             if (++calls == 2) throw std::runtime_error("consumer failed");
                         },
                         2),
                     std::runtime_error);
        EXPECT_EQ(calls, 2);
    }
    {
        PhotoStack stack(paths);
        ptm::Exec exec;
        exec.threads = 2;
        exec.progress = [](double f) { return f < 0.3; };
        int rows = 0;
        EXPECT_THROW(streamPhotos(
                         stack, exec, [&](std::span<const ptm::ImageView> v, int) { rows += v[0].height; }, 1),
                     ptm::Cancelled);
        EXPECT_LT(rows, 8);
    }
}

}  // namespace
