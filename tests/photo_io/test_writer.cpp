// SPDX-License-Identifier: Apache-2.0
// photo_io's encoders (ptm/photo_io/writer.hpp) against its decoders: every layout they write
// reads back sample for sample, and layouts they cannot hold are refused.
#include <gtest/gtest.h>

#include <cstring>
#include <vector>

#include "ptm/error.hpp"
#include "ptm/photo_io/reader.hpp"
#include "ptm/photo_io/writer.hpp"

namespace {

using ptm::photo_io::encodePfm;
using ptm::photo_io::encodePng;
using ptm::photo_io::encodePnm;

// All rows of a decoded file, packed.
std::vector<std::uint8_t> decodeAll(std::vector<std::uint8_t> bytes, const char* name, int width, int height,
                                    int channels, ptm::SampleType type) {
    auto reader = ptm::photo_io::openImageBytes(std::move(bytes), name);
    EXPECT_EQ(reader->width(), width);
    EXPECT_EQ(reader->height(), height);
    EXPECT_EQ(reader->channels(), channels);
    EXPECT_EQ(reader->type(), type);
    std::vector<std::uint8_t> rows(reader->rowBytes() * std::size_t(height));
    reader->readRows(rows.data(), height);
    return rows;
}

template <typename T>
std::vector<T> ramp(std::size_t n, unsigned step) {
    std::vector<T> v(n);
    for (std::size_t i = 0; i < n; ++i) v[i] = T((i * step + 7) % (sizeof(T) == 1 ? 256 : 65536));
    return v;
}

template <typename T>
std::vector<std::uint8_t> bytesOf(const std::vector<T>& v) {
    std::vector<std::uint8_t> b(v.size() * sizeof(T));
    std::memcpy(b.data(), v.data(), b.size());
    return b;
}

TEST(PhotoIoWriter, PngOf8And16BitGrayAndRgbReadsBack) {
    const int w = 7, h = 5;
    for (int channels : {1, 3}) {
        const auto narrow = ramp<std::uint8_t>(std::size_t(w) * h * channels, 37);
        EXPECT_EQ(decodeAll(encodePng(w, h, channels, 8, narrow.data()), "x.png", w, h, channels, ptm::SampleType::U8),
                  narrow);
        const auto wide = ramp<std::uint16_t>(std::size_t(w) * h * channels, 4099);
        EXPECT_EQ(decodeAll(encodePng(w, h, channels, 16, wide.data()), "x.png", w, h, channels, ptm::SampleType::U16),
                  bytesOf(wide));
    }
}

TEST(PhotoIoWriter, PngWithAlphaDropsItOnReadAndKeepsText) {
    const int w = 3, h = 2;
    const auto rgba = ramp<std::uint8_t>(std::size_t(w) * h * 4, 11);
    const std::vector<std::uint8_t> png = encodePng(w, h, 4, 8, rgba.data(), {{"Software", "ptmkit"}});
    const std::string text(png.begin(), png.end());
    EXPECT_NE(text.find("tEXtSoftware"), std::string::npos);
    std::vector<std::uint8_t> rgb;
    for (std::size_t p = 0; p < std::size_t(w) * h; ++p) rgb.insert(rgb.end(), &rgba[4 * p], &rgba[4 * p + 3]);
    EXPECT_EQ(decodeAll(png, "x.png", w, h, 3, ptm::SampleType::U8), rgb);
    EXPECT_THROW(encodePng(w, h, 3, 8, rgba.data(), {{"", "no keyword"}}), ptm::Error);
}

TEST(PhotoIoWriter, PnmOf8And16BitReadsBack) {
    const int w = 6, h = 4;
    for (int channels : {1, 3}) {
        const char* name = channels == 3 ? "x.ppm" : "x.pgm";
        const auto narrow = ramp<std::uint8_t>(std::size_t(w) * h * channels, 53);
        EXPECT_EQ(decodeAll(encodePnm(w, h, channels, 8, narrow.data()), name, w, h, channels, ptm::SampleType::U8),
                  narrow);
        const auto wide = ramp<std::uint16_t>(std::size_t(w) * h * channels, 8191);
        const std::vector<std::uint8_t> file = encodePnm(w, h, channels, 16, wide.data());
        EXPECT_EQ(std::string(file.begin(), file.begin() + 2), channels == 3 ? "P6" : "P5");
        EXPECT_EQ(decodeAll(file, name, w, h, channels, ptm::SampleType::U16), bytesOf(wide));
    }
}

TEST(PhotoIoWriter, PfmReadsBackTopRowFirst) {
    const int w = 5, h = 3;
    for (int channels : {1, 3}) {
        std::vector<float> samples(std::size_t(w) * h * channels);
        for (std::size_t i = 0; i < samples.size(); ++i) samples[i] = float(i) * 0.25f - 2.0f;
        EXPECT_EQ(decodeAll(encodePfm(w, h, channels, samples.data()), "x.pfm", w, h, channels, ptm::SampleType::F32),
                  bytesOf(samples));
    }
}

TEST(PhotoIoWriter, RefusesLayoutsTheFormatsCannotHold) {
    const std::vector<std::uint8_t> pixels(64, 1);
    const std::vector<float> floats(64, 0.5f);
    EXPECT_THROW(encodePng(2, 2, 5, 8, pixels.data()), ptm::Error);
    EXPECT_THROW(encodePng(2, 2, 3, 12, pixels.data()), ptm::Error);
    EXPECT_THROW(encodePng(0, 2, 3, 8, pixels.data()), ptm::Error);
    EXPECT_THROW(encodePnm(2, 2, 2, 8, pixels.data()), ptm::Error);
    EXPECT_THROW(encodePnm(2, 2, 3, 12, pixels.data()), ptm::Error);
    EXPECT_THROW(encodePfm(2, 2, 4, floats.data()), ptm::Error);
    EXPECT_THROW(encodePfm(2, 0, 3, floats.data()), ptm::Error);
}

}  // namespace
