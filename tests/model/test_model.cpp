// SPDX-License-Identifier: Apache-2.0
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <numeric>
#include <thread>
#include <vector>

#include "parallel/parallel.hpp"
#include "ptm/error.hpp"
#include "ptm/model.hpp"

using namespace ptm;

TEST(Model, ConstructsZeroedPlanes) {
    Ptm p(5, 3, Kind::Rgb);
    EXPECT_EQ(p.planes(), 18);
    EXPECT_EQ(p.data().size(), 5u * 3u * 18u);
    EXPECT_EQ(std::accumulate(p.data().begin(), p.data().end(), 0.0f), 0.0f);
    p.at(17, 4, 2) = 1.5f;
    EXPECT_EQ(p.plane(17)[2 * 5 + 4], 1.5f);
}

// PlaneStorage behaves like a vector of its size: copies are deep, moves leave the source empty,
// and blocks large enough for huge pages come zeroed as small ones do.
TEST(Model, PlaneStorageCopiesDeeplyAndMovesOut) {
    for (std::size_t n : {std::size_t(0), std::size_t(7), std::size_t(3) << 20}) {
        PlaneStorage a(n);
        EXPECT_EQ(a.size(), n);
        EXPECT_EQ(a.empty(), n == 0);
        EXPECT_EQ(std::accumulate(a.begin(), a.end(), 0.0f), 0.0f);
        if (n) a[n - 1] = 5.0f;
        PlaneStorage b = a;
        EXPECT_TRUE(b == a);
        if (n) {
            EXPECT_NE(b.data(), a.data());
            b[0] = 1.0f;
            EXPECT_FALSE(b == a);
            EXPECT_EQ(a[0], 0.0f);
        }
        PlaneStorage c = std::move(a);
        EXPECT_EQ(c.size(), n);
        EXPECT_EQ(a.size(), 0u);  // NOLINT(bugprone-use-after-move): moved-from is empty by contract
        EXPECT_EQ(a.data(), nullptr);
        a = c;
        EXPECT_TRUE(a == c);
        c = std::move(b);
        EXPECT_EQ(c.size(), n);
    }
    Ptm p(3, 2, Kind::Lrgb);
    p.at(4, 1, 1) = 2.0f;
    const Ptm q = p;
    EXPECT_EQ(q.at(4, 1, 1), 2.0f);
    EXPECT_NE(q.plane(0), p.plane(0));
}

TEST(Model, RejectsBadSizes) {
    EXPECT_THROW(Ptm(0, 3, Kind::Lrgb), Error);
    EXPECT_THROW(Ptm(3, -1, Kind::Lrgb), Error);
    EXPECT_THROW(Ptm(Ptm::kMaxDimension + 1, 1, Kind::Lrgb), Error);
}

TEST(Model, ErrorCarriesFileAndField) {
    Error e("expected 6 numbers, found 5", "a.ptm", "scale");
    EXPECT_STREQ(e.what(), "a.ptm: scale: expected 6 numbers, found 5");
    EXPECT_EQ(e.file(), "a.ptm");
    EXPECT_EQ(e.field(), "scale");
    EXPECT_EQ(e.reason(), "expected 6 numbers, found 5");
}

TEST(Model, NormalizedRejectsZero) {
    EXPECT_THROW(normalized({0, 0, 0}), Error);
    Vec3 v = normalized({3, 0, 4});
    EXPECT_FLOAT_EQ(v.x, 0.6f);
    EXPECT_FLOAT_EQ(v.z, 0.8f);
}

TEST(Model, InterleavedViewRoundTripsThroughToPtm) {
    const int w = 4, h = 3, ch = 9;
    std::vector<float> buf(std::size_t(w) * h * ch);
    for (std::size_t i = 0; i < buf.size(); ++i) buf[i] = float(i);
    // colour stored B,G,R as OpenCV does: plane 6 (R) is channel 8.
    const int order[9] = {0, 1, 2, 3, 4, 5, 8, 7, 6};
    Ptm p = toPtm(CoeffView::interleaved(buf.data(), w, h, Kind::Lrgb, ch, w * ch, order));
    EXPECT_EQ(p.at(0, 1, 2), buf[(2 * w + 1) * ch + 0]);
    EXPECT_EQ(p.at(6, 1, 2), buf[(2 * w + 1) * ch + 8]);
    EXPECT_EQ(p.at(8, 3, 0), buf[(0 * w + 3) * ch + 6]);
    EXPECT_EQ(CoeffView::of(p).at(6, 1, 2), p.at(6, 1, 2));
}

TEST(Model, CropCopiesTheRegionAndChecksBounds) {
    Ptm p(6, 4, Kind::Lrgb);
    for (std::size_t i = 0; i < p.data().size(); ++i) p.data()[i] = float(i);
    p.attributes["ptm:colorspace"] = "sRGB";
    const Ptm c = crop(p, 2, 1, 3, 2);
    ASSERT_EQ(c.width(), 3);
    ASSERT_EQ(c.height(), 2);
    for (int plane = 0; plane < 9; ++plane)
        for (int y = 0; y < 2; ++y)
            for (int x = 0; x < 3; ++x) EXPECT_EQ(c.at(plane, x, y), p.at(plane, x + 2, y + 1));
    EXPECT_EQ(c.attributes.at("ptm:colorspace"), "sRGB");
    EXPECT_THROW(crop(p, 4, 0, 3, 1), Error);
    EXPECT_THROW(crop(p, 0, 0, 0, 1), Error);
    EXPECT_THROW(crop(p, -1, 0, 2, 2), Error);
}

TEST(Parallel, CoversEveryItemOnceForAnyThreadCount) {
    for (int threads : {1, 2, 3, 8, 16}) {
        std::vector<std::atomic<int>> hits(1001);
        Exec exec;
        exec.threads = threads;
        detail::parallelFor(1001, 17, exec, [&](std::int64_t b, std::int64_t e) {
            for (auto i = b; i < e; ++i) hits[std::size_t(i)]++;
        });
        for (auto& h : hits) ASSERT_EQ(h.load(), 1) << threads;
    }
}

// The pool's workers sleep between regions: thousands of short regions, nested and started
// from several threads at once, must all finish (no lost wake-up, no waiting on a busy pool).
TEST(Parallel, ManyShortNestedAndConcurrentRegionsFinish) {
    std::vector<std::thread> callers;
    std::vector<std::int64_t> sums(4, 0);
    for (std::size_t c = 0; c < sums.size(); ++c)
        callers.emplace_back([&, c] {
            Exec exec;
            exec.threads = 16;
            for (int region = 0; region < 500; ++region) {
                std::atomic<std::int64_t> sum{0};
                detail::parallelFor(8, 1, exec, [&](std::int64_t b, std::int64_t e) {
                    for (auto i = b; i < e; ++i)
                        detail::parallelFor(4, 1, exec, [&](std::int64_t b2, std::int64_t e2) {
                            for (auto j = b2; j < e2; ++j) sum += i * 4 + j;
                        });
                });
                sums[c] += sum.load();
            }
        });
    for (std::thread& t : callers) t.join();
    for (const std::int64_t s : sums) EXPECT_EQ(s, 500 * (31 * 32 / 2));
}

TEST(Parallel, ReportsTheErrorOfTheLowestFailingChunkForAnyThreadCount) {
    // Error messages must not depend on timing: every chunk from 3 on fails, chunk 3 is reported
    // even though it fails last (it sleeps first).
    for (int threads : {1, 2, 4, 8})
        for (int repeat = 0; repeat < 10; ++repeat) {
            Exec exec;
            exec.threads = threads;
            try {
                detail::parallelFor(64, 1, exec, [](std::int64_t b, std::int64_t) {
                    if (b == 3) std::this_thread::sleep_for(std::chrono::milliseconds(2));
                    if (b >= 3) throw Error("chunk " + std::to_string(b));
                });
                FAIL() << "no error";
            } catch (const Error& e) {
                ASSERT_STREQ(e.what(), "chunk 3") << threads << " threads";
            }
        }
}

TEST(Parallel, PropagatesExceptionsAndCancels) {
    Exec exec;
    exec.threads = 2;
    EXPECT_THROW(detail::parallelFor(100, 1, exec,
                                     [](std::int64_t b, std::int64_t) {
                                         if (b == 50) throw Error("boom");
                                     }),
                 Error);
    // Progress is reported by the calling thread between its own chunks; with two threads the
    // worker may take every chunk first, so cancellation is checked on one thread.
    exec.threads = 1;
    exec.progress = [](double f) { return f < 0.3; };
    EXPECT_THROW(detail::parallelFor(100, 1, exec, [](std::int64_t, std::int64_t) {}), Cancelled);
}

TEST(Model, LrgbToRgbKeepsTheReflectanceExactly) {
    Ptm lrgb(5, 3, Kind::Lrgb);
    for (int p = 0; p < lrgb.planes(); ++p)
        for (std::size_t i = 0; i < lrgb.pixelCount(); ++i) lrgb.plane(p)[i] = 0.01f * float(p + 1) * float(i + 2);
    lrgb.attributes["ptm:note"] = "kept";
    lrgb.file.format = FileFormat::Lrgb;
    const Ptm rgb = lrgbToRgb(lrgb);
    ASSERT_EQ(rgb.kind(), Kind::Rgb);
    EXPECT_EQ(rgb.attributes, lrgb.attributes);
    EXPECT_NE(rgb.file.format, FileFormat::Lrgb);  // the LRGB file's facts do not describe it
    for (int c = 0; c < 3; ++c)
        for (int k = 0; k < 6; ++k)
            for (std::size_t i = 0; i < lrgb.pixelCount(); ++i)
                EXPECT_EQ(rgb.plane(rgbCoeffPlane(c, k))[i],
                          lrgb.plane(lrgbColourPlane(c))[i] * lrgb.plane(lrgbCoeffPlane(k))[i]);
    EXPECT_THROW(lrgbToRgb(rgb), Error);
}
