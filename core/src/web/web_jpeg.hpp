// SPDX-License-Identifier: Apache-2.0
#pragma once
// RGB JPEGs of the web format: three coefficient planes per image.

#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace ptm::detail {

/// Decodes an RGB (or grayscale, repeated) JPEG of exactly width x height pixels into
/// out[(y * width + x) * 3 + c]. Throws ptm::Error naming `file` for a corrupt stream,
/// a libjpeg warning or another size.
void decodeRgbJpeg(std::span<const std::uint8_t> stream, int width, int height, std::uint8_t* out,
                   const std::string& file);
/// Reads the size of a JPEG from its header only. Throws ptm::Error naming `file`.
void rgbJpegSize(std::span<const std::uint8_t> stream, int& width, int& height, const std::string& file);
/// Encodes width x height RGB pixels (rowStride bytes apart) as a baseline YCbCr 4:4:4 JPEG
/// of `quality`, every component quantised with the luminance table (the channels are
/// independent planes, not a photo's colour).
std::vector<std::uint8_t> encodeRgbJpeg(const std::uint8_t* pixels, int width, int height, std::size_t rowStride,
                                        int quality);

}  // namespace ptm::detail
