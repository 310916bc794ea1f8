// SPDX-License-Identifier: Apache-2.0
#include "image_save.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <string>

#include "cli.hpp"
#include "oiio_module.hpp"
#include "ptm/error.hpp"
#include "ptm/file_io.hpp"
#include "ptm/format.hpp"
#include "ptm/photo_io/writer.hpp"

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

void checkChannels(const std::string& path, int channels, int lo, int hi, const char* format) {
    if (channels < lo || channels > hi)
        throw ptm::Error(std::string(format) + " holds " + std::to_string(lo) + ".." + std::to_string(hi) +
                             " channels, not " + std::to_string(channels) + " (use .exr or .tif)",
                         path);
}

// PPM/PGM (binary): 8-bit, or 16-bit with maxval 65535.
void writePnm(const std::string& path, int w, int h, int channels, int bits, const void* samples) {
    checkChannels(path, channels, 1, 3, "PPM/PGM");
    if (channels == 2) throw ptm::Error("PPM/PGM holds 1 or 3 channels, not 2", path);
    ptm::writeFileAtomically(path, ptm::photo_io::encodePnm(w, h, channels, bits, samples));
}

// PFM: floats as they are.
void writePfm(const std::string& path, const FloatImage& img) {
    if (img.channels != 1 && img.channels != 3)
        throw ptm::Error("PFM holds 1 or 3 channels, not " + std::to_string(img.channels) + " (use .exr or .tif)",
                         path);
    ptm::writeFileAtomically(path, ptm::photo_io::encodePfm(img.width, img.height, img.channels, img.pixels.data()));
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

namespace {
void writePng(const std::string& path, int width, int height, int channels, int bits, const void* samples) {
    checkChannels(path, channels, 1, 4, "PNG");
    std::vector<std::uint8_t> bytes;
    try {
        bytes = ptm::photo_io::encodePng(width, height, channels, bits, samples);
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
            writePnm(path, width, height, channels, 8, data);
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
        return writePnm(path, image.width, image.height, image.channels, integerBits,
                        integerBits == 16 ? static_cast<const void*>(wide.data()) : narrow.data());
    writePng(path, image.width, image.height, image.channels, integerBits,
             integerBits == 16 ? static_cast<const void*>(wide.data()) : narrow.data());
}

}  // namespace ptmkit
