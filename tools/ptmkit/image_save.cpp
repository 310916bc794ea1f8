// SPDX-License-Identifier: Apache-2.0
#include "image_save.hpp"

#include <png.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <csetjmp>
#include <cstdio>
#include <cstring>
#include <string>

#include "cli.hpp"
#include "oiio_module.hpp"
#include "ptm/error.hpp"
#include "ptm/file_io.hpp"
#include "ptm/format.hpp"

namespace ptmkit {
namespace {

std::uint16_t quantise16(float v) {
    if (!(v > 0.0f)) return 0;  // also NaN
    if (v >= 1.0f) return 65535;
    return std::uint16_t(v * 65535.0f + 0.5f);
}

std::uint8_t quantise8(float v) {
    if (!(v > 0.0f)) return 0;
    if (v >= 1.0f) return 255;
    return std::uint8_t(v * 255.0f + 0.5f);
}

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

void checkChannels(const std::string& path, int channels, int lo, int hi, const char* format) {
    if (channels < lo || channels > hi)
        throw ptm::Error(std::string(format) + " holds " + std::to_string(lo) + ".." + std::to_string(hi) +
                             " channels, not " + std::to_string(channels) + " (use .exr or .tif)",
                         path);
}

std::string pnmHeader(const char* magic, int w, int h, const char* tail) {
    return std::string(magic) + "\n" + std::to_string(w) + " " + std::to_string(h) + "\n" + tail + "\n";
}

void writeBytes(const std::string& path, const std::string& header, const std::vector<std::uint8_t>& body) {
    std::vector<std::uint8_t> all(header.begin(), header.end());
    all.insert(all.end(), body.begin(), body.end());
    ptm::writeFileAtomically(path, all);
}

// PPM/PGM (binary): 8-bit, or 16-bit big-endian with maxval 65535.
void writePnm(const std::string& path, int w, int h, int channels, int bits, const std::uint16_t* wide,
              const std::uint8_t* narrow) {
    checkChannels(path, channels, 1, 3, "PPM/PGM");
    if (channels == 2) throw ptm::Error("PPM/PGM holds 1 or 3 channels, not 2", path);
    const std::size_t n = std::size_t(w) * h * channels;
    std::vector<std::uint8_t> body;
    if (bits == 16) {
        body.resize(n * 2);
        for (std::size_t i = 0; i < n; ++i) {
            body[2 * i] = std::uint8_t(wide[i] >> 8);
            body[2 * i + 1] = std::uint8_t(wide[i] & 0xff);
        }
    } else {
        body.assign(narrow, narrow + n);
    }
    writeBytes(path, pnmHeader(channels == 3 ? "P6" : "P5", w, h, bits == 16 ? "65535" : "255"), body);
}

// PFM: little-endian floats (negative scale), rows bottom-up as the format requires.
void writePfm(const std::string& path, const FloatImage& img) {
    if (img.channels != 1 && img.channels != 3)
        throw ptm::Error("PFM holds 1 or 3 channels, not " + std::to_string(img.channels) + " (use .exr or .tif)",
                         path);
    const std::size_t row = std::size_t(img.width) * img.channels;
    std::vector<std::uint8_t> body(row * img.height * sizeof(float));
    for (int y = 0; y < img.height; ++y)
        std::memcpy(body.data() + std::size_t(img.height - 1 - y) * row * sizeof(float),
                    img.pixels.data() + std::size_t(y) * row, row * sizeof(float));
    static_assert(sizeof(float) == 4);
    writeBytes(path, pnmHeader(img.channels == 3 ? "PF" : "Pf", img.width, img.height, "-1.0"), body);
}

void checkImage(const std::string& path, const FloatImage& img) {
    if (img.width < 1 || img.height < 1 || img.channels < 1 ||
        img.pixels.size() != std::size_t(img.width) * img.height * img.channels)
        throw ptm::Error("internal: inconsistent image buffer", path);
}

}  // namespace

ImageType imageTypeFor(const std::string& path) {
    const std::string ext = fileExtension(path);
    if (ext == "png") return ImageType::Png;
    if (ext == "ppm" || ext == "pgm") return ImageType::Ppm;
    if (ext == "pfm") return ImageType::Pfm;
    if (ext == "exr") return ImageType::Exr;
    if (ext == "tif" || ext == "tiff") return ImageType::Tiff;
    throw UsageError("'" + path + "': unsupported image type (use .png, .ppm, .pgm, .pfm, .exr or .tif)");
}

bool isFloatType(ImageType type) { return type == ImageType::Pfm || type == ImageType::Exr || type == ImageType::Tiff; }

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

namespace {
void writePng(const std::string& path, int width, int height, int channels, int bits, const void* samples) {
    checkChannels(path, channels, 1, 4, "PNG");
    std::vector<std::uint8_t> bytes;
    try {
        bytes = encodePng(width, height, channels, bits, samples);
    } catch (const ptm::Error& e) {
        throw ptm::Error(e.what(), path);
    }
    ptm::writeFileAtomically(path, bytes);
}
}  // namespace

void writeImage8(const std::string& path, int width, int height, int channels, const std::uint8_t* data) {
    switch (imageTypeFor(path)) {
        case ImageType::Png:
            writePng(path, width, height, channels, 8, data);
            return;
        case ImageType::Ppm:
            writePnm(path, width, height, channels, 8, nullptr, data);
            return;
        default: {
            FloatImage img{width, height, channels, {}, {}, {}};
            img.pixels.resize(std::size_t(width) * height * channels);
            std::transform(data, data + img.pixels.size(), img.pixels.begin(),
                           [](std::uint8_t b) { return b / 255.0f; });
            writeImage(path, img);
        }
    }
}

void writeImage(const std::string& path, const FloatImage& image, int integerBits) {
    checkImage(path, image);
    if (integerBits != 8 && integerBits != 16) throw UsageError("bit depth must be 8 or 16");
    const ImageType type = imageTypeFor(path);
    if (type == ImageType::Pfm) return writePfm(path, image);
    if (type == ImageType::Exr || type == ImageType::Tiff) return oiio::writeImage(path, image);
    // PNG or PPM: quantise.
    const std::size_t n = image.pixels.size();
    std::vector<std::uint16_t> wide;
    std::vector<std::uint8_t> narrow;
    if (integerBits == 16) {
        wide.resize(n);
        std::transform(image.pixels.begin(), image.pixels.end(), wide.begin(), quantise16);
    } else {
        narrow.resize(n);
        std::transform(image.pixels.begin(), image.pixels.end(), narrow.begin(), quantise8);
    }
    if (type == ImageType::Ppm)
        return writePnm(path, image.width, image.height, image.channels, integerBits, wide.data(), narrow.data());
    writePng(path, image.width, image.height, image.channels, integerBits,
             integerBits == 16 ? static_cast<const void*>(wide.data()) : narrow.data());
}

}  // namespace ptmkit
