// SPDX-License-Identifier: Apache-2.0
// The web format's RGB plane JPEGs, through the core's one JPEG codec (format/jpeg_codec.cpp).
#include "web/web_jpeg.hpp"

#include "format/codec.hpp"

namespace ptm::detail {

void decodeRgbJpeg(std::span<const std::uint8_t> stream, int width, int height, std::uint8_t* out,
                   const std::string& file) {
    decodeJpeg(stream, 3, width, height, out, file, {});
}

void rgbJpegSize(std::span<const std::uint8_t> stream, int& width, int& height, const std::string& file) {
    jpegSize(stream, width, height, file, {});
}

std::vector<std::uint8_t> encodeRgbJpeg(const std::uint8_t* pixels, int width, int height, std::size_t rowStride,
                                        int quality) {
    // The standard Huffman tables: one pass per tile.
    return encodeJpeg(pixels, width, height, rowStride, 3, JpegEncoding{quality, 0, false});
}

}  // namespace ptm::detail
