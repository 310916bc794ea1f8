// SPDX-License-Identifier: Apache-2.0
// The JPEG model the writer chooses with (format/jpeg_model.hpp) against libjpeg itself: its
// tables are libjpeg's, and its bytes, error and reconstruction stay close to a real round trip.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "ptm_test/test_data.hpp"
#include "format/codec.hpp"
#include "format/jpeg_model.hpp"
#include "ptm/format.hpp"

using namespace ptm;

namespace {

// The 64 steps of a stream's first DQT segment (stored in zigzag order, 8-bit).
detail::JpegSteps dqtOf(const std::vector<std::uint8_t>& s) {
    detail::JpegSteps steps{};
    for (std::size_t i = 2; i + 4 < s.size();) {
        const std::size_t length = std::size_t(s[i + 2]) << 8 | s[i + 3];
        if (s[i + 1] == 0xDB) {
            for (int k = 0; k < 64; ++k) steps[std::size_t(k)] = s[i + 5 + std::size_t(k)];
            return steps;
        }
        i += 2 + length;
    }
    ADD_FAILURE() << "no DQT";
    return steps;
}

// A plane with edges, gradients and noise, like a coefficient plane.
std::vector<std::uint8_t> texturedPlane(int w, int h) {
    std::vector<std::uint8_t> p(std::size_t(w) * h);
    std::uint32_t state = 7;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            state = state * 1664525u + 1013904223u;
            const double v =
                128 + 60 * std::sin(x * 0.05) * std::cos(y * 0.07) + (x / 24 % 2 ? 25 : -25) + double(state >> 28) - 8;
            p[std::size_t(y) * w + x] = std::uint8_t(std::clamp(v, 0.0, 255.0));
        }
    return p;
}

struct Comparison {
    double modelBytes, realBytes, modelError, realError, reconstructionDiff;
};

Comparison compare(const std::vector<std::uint8_t>& plane, int w, int h, int quality, int flatStep) {
    const std::vector<std::uint8_t> stream = detail::encodeGrayJpeg(plane.data(), w, h, quality, flatStep);
    std::vector<std::uint8_t> decoded(plane.size()), rebuilt(plane.size());
    detail::decodeGrayJpeg(stream, w, h, decoded.data(), "x", "plane");
    const detail::JpegSteps steps = detail::jpegSteps(quality, flatStep);
    const detail::JpegBlocks blocks = detail::jpegBlocks(plane.data(), w, h, nullptr);
    const detail::JpegEstimate e = detail::estimateJpeg(blocks, steps);
    detail::reconstructJpeg(blocks, steps, rebuilt.data());
    double realError = 0, diff = 0;
    for (std::size_t i = 0; i < plane.size(); ++i) {
        const double d = double(plane[i]) - double(decoded[i]);
        realError += d * d;
        diff += std::fabs(double(rebuilt[i]) - double(decoded[i]));
    }
    return {e.entropyBytes + e.headerBytes, double(stream.size()), e.error, realError, diff / double(plane.size())};
}

void expectClose(const Comparison& c, const char* what) {
    std::printf("%s: bytes model %.0f real %.0f (%.3f), error model %.0f real %.0f (%.3f), |rebuilt - decoded| %.3f\n",
                what, c.modelBytes, c.realBytes, c.modelBytes / c.realBytes, c.modelError, c.realError,
                c.modelError / c.realError, c.reconstructionDiff);
    EXPECT_NEAR(c.modelBytes / c.realBytes, 1.0, 0.03) << what;
    EXPECT_NEAR(c.modelError / c.realError, 1.0, 0.15) << what;
    // Different rounding of the integer DCT moves a few coefficients by a step: within a level on average.
    EXPECT_LT(c.reconstructionDiff, 1.0) << what;
}

}  // namespace

TEST(JpegModel, StepsAreTheTablesLibjpegCodesWith) {
    const std::vector<std::uint8_t> plane = texturedPlane(64, 32);
    for (const int quality : {10, 50, 75, 90, 95, 100})
        EXPECT_EQ(detail::jpegSteps(quality, 0), dqtOf(detail::encodeGrayJpeg(plane.data(), 64, 32, quality)))
            << "quality " << quality;
    for (const int step : {1, 3, 16, 24})
        EXPECT_EQ(detail::jpegSteps(90, step), dqtOf(detail::encodeGrayJpeg(plane.data(), 64, 32, 90, step)))
            << "step " << step;
}

TEST(JpegModel, BytesErrorAndReconstructionFollowLibjpegOnATexturedPlane) {
    // 100 x 60: partial blocks at the right and bottom edges (padded by repetition).
    const std::vector<std::uint8_t> plane = texturedPlane(100, 60);
    for (const auto& [quality, step] : {std::pair{90, 0}, {75, 0}, {90, 2}, {90, 6}, {90, 16}}) {
        char what[64];
        std::snprintf(what, sizeof what, "q%d step %d", quality, step);
        expectClose(compare(plane, 100, 60, quality, step), what);
    }
}

TEST(JpegModel, BytesAndErrorFollowLibjpegOnTheTabletsPlanes) {
    PTMKIT_REQUIRE_DATA(path, "ptm/tablet1.ptm");
    const Ptm p = readPtm(path);
    for (const int plane : {0, 3, 5, 7}) {
        std::vector<std::uint8_t> bytes(p.pixelCount());
        for (std::size_t i = 0; i < bytes.size(); ++i)
            bytes[i] = std::uint8_t(
                std::clamp(int(p.plane(plane)[i] * (plane < 6 ? 255 / p.file.scale[std::size_t(plane)] : 255) +
                               (plane < 6 ? p.file.bias[std::size_t(plane)] : 0) + 0.5),
                           0, 255));
        for (const int step : {0, 4, 12}) {
            char what[64];
            std::snprintf(what, sizeof what, "tablet plane %d step %d", plane, step);
            expectClose(compare(bytes, p.width(), p.height(), 90, step), what);
        }
    }
}
