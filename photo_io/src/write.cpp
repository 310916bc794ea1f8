// SPDX-License-Identifier: Apache-2.0
// The encoders of ptm/photo_io/writer.hpp: PNG through libpng, PGM/PPM and PFM by hand.
#include "ptm/photo_io/writer.hpp"

#include <png.h>

#include <csetjmp>
#include <cstdio>
#include <cstring>

#include "ptm/error.hpp"

namespace ptm::photo_io {
namespace {

struct PngWriteState {
    std::vector<std::uint8_t>* out;
    char message[256];
};

void pngWrite(png_structp png, png_bytep data, png_size_t length) {
    auto* state = static_cast<PngWriteState*>(png_get_io_ptr(png));
    try {  // no C++ exception may cross libpng's C frames
        state->out->insert(state->out->end(), data, data + length);
    } catch (...) {
        png_error(png, "out of memory");
    }
}

void pngFlush(png_structp) {}

void pngError(png_structp png, png_const_charp message) {
    auto* state = static_cast<PngWriteState*>(png_get_error_ptr(png));
    std::snprintf(state->message, sizeof state->message, "%s", message);
    png_longjmp(png, 1);
}

void pngWarning(png_structp, png_const_charp) {}

void checkLayout(const char* format, int width, int height, int channels, bool channelsOk, int bits, bool bitsOk) {
    if (width < 1 || height < 1 || !channelsOk || !bitsOk)
        throw ptm::Error(std::string(format) + ": unsupported layout (" + std::to_string(width) + "x" +
                         std::to_string(height) + ", " + std::to_string(channels) + " channels, " +
                         std::to_string(bits) + " bits)");
}

std::vector<std::uint8_t> withHeader(const char* magic, int width, int height, const char* tail, std::size_t body) {
    const std::string header =
        std::string(magic) + "\n" + std::to_string(width) + " " + std::to_string(height) + "\n" + tail + "\n";
    std::vector<std::uint8_t> out;
    out.reserve(header.size() + body);
    out.assign(header.begin(), header.end());
    return out;
}

}  // namespace

std::vector<std::uint8_t> encodePng(int width, int height, int channels, int bits, const void* samples,
                                    const std::map<std::string, std::string>& text) {
    if (channels < 1 || channels > 4 || (bits != 8 && bits != 16) || width < 1 || height < 1)
        throw ptm::Error("PNG: unsupported layout (" + std::to_string(channels) + " channels, " + std::to_string(bits) +
                         " bits)");
    static const int colourTypes[] = {PNG_COLOR_TYPE_GRAY, PNG_COLOR_TYPE_GRAY_ALPHA, PNG_COLOR_TYPE_RGB,
                                      PNG_COLOR_TYPE_RGB_ALPHA};
    const std::size_t rowBytes = std::size_t(width) * channels * (bits / 8);
    // 16-bit PNG samples are big-endian: convert before libpng runs so no C++ object lives
    // across the setjmp below.
    std::vector<std::uint8_t> rows(rowBytes * height);
    if (bits == 16) {
        const auto* s = static_cast<const std::uint16_t*>(samples);
        for (std::size_t i = 0; i < rows.size() / 2; ++i) {
            rows[2 * i] = std::uint8_t(s[i] >> 8);
            rows[2 * i + 1] = std::uint8_t(s[i] & 0xff);
        }
    } else {
        std::memcpy(rows.data(), samples, rows.size());
    }
    std::vector<png_bytep> rowPointers(height);
    for (int y = 0; y < height; ++y) rowPointers[y] = rows.data() + std::size_t(y) * rowBytes;
    std::vector<std::uint8_t> out;
    out.reserve(rows.size() / 2 + 1024);
    std::vector<png_text> chunks;  // point into `text`, which outlives the encoder
    for (const auto& [key, value] : text) {
        if (key.empty() || key.size() > 79)
            throw ptm::Error("PNG: tEXt keyword '" + key + "' must have 1..79 characters");
        png_text t{};
        t.compression = PNG_TEXT_COMPRESSION_NONE;
        t.key = const_cast<char*>(key.c_str());
        t.text = const_cast<char*>(value.c_str());
        t.text_length = value.size();
        chunks.push_back(t);
    }

    PngWriteState state{&out, {0}};
    png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, &state, pngError, pngWarning);
    if (!png) throw ptm::Error("PNG: out of memory");
    png_infop info = png_create_info_struct(png);
    if (!info || setjmp(png_jmpbuf(png))) {
        png_destroy_write_struct(&png, info ? &info : nullptr);
        throw ptm::Error(std::string("PNG encoder: ") + (state.message[0] ? state.message : "out of memory"));
    }
    png_set_write_fn(png, &state, pngWrite, pngFlush);
    png_set_compression_level(png, 6);
    png_set_IHDR(png, info, png_uint_32(width), png_uint_32(height), bits, colourTypes[channels - 1],
                 PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
    if (!chunks.empty()) png_set_text(png, info, chunks.data(), int(chunks.size()));
    png_write_info(png, info);
    png_write_image(png, rowPointers.data());
    png_write_end(png, info);
    png_destroy_write_struct(&png, &info);
    return out;
}

std::vector<std::uint8_t> encodePnm(int width, int height, int channels, int bits, const void* samples) {
    checkLayout("PGM/PPM", width, height, channels, channels == 1 || channels == 3, bits, bits == 8 || bits == 16);
    const std::size_t n = std::size_t(width) * std::size_t(height) * std::size_t(channels);
    std::vector<std::uint8_t> out =
        withHeader(channels == 3 ? "P6" : "P5", width, height, bits == 16 ? "65535" : "255", n * std::size_t(bits / 8));
    if (bits == 16) {
        const auto* s = static_cast<const std::uint16_t*>(samples);
        for (std::size_t i = 0; i < n; ++i) {
            out.push_back(std::uint8_t(s[i] >> 8));
            out.push_back(std::uint8_t(s[i] & 0xff));
        }
    } else {
        const auto* s = static_cast<const std::uint8_t*>(samples);
        out.insert(out.end(), s, s + n);
    }
    return out;
}

std::vector<std::uint8_t> encodePfm(int width, int height, int channels, const float* samples) {
    checkLayout("PFM", width, height, channels, channels == 1 || channels == 3, 32, true);
    static_assert(sizeof(float) == 4);
    const std::size_t row = std::size_t(width) * std::size_t(channels) * sizeof(float);
    // The negative scale says little-endian: the samples are stored as this (x86) host holds them.
    std::vector<std::uint8_t> out = withHeader(channels == 3 ? "PF" : "Pf", width, height, "-1.0", row * height);
    const std::size_t header = out.size();
    out.resize(header + row * std::size_t(height));
    for (int y = 0; y < height; ++y)
        std::memcpy(out.data() + header + std::size_t(height - 1 - y) * row,
                    reinterpret_cast<const std::uint8_t*>(samples) + std::size_t(y) * row, row);
    return out;
}

}  // namespace ptm::photo_io
