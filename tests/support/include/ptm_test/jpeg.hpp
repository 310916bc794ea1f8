// SPDX-License-Identifier: Apache-2.0
#pragma once
/// @file jpeg.hpp
/// The tests' one JPEG maker (libjpeg), for the photo decoders' tests and the fuzzers' seeds:
/// grey or RGB, baseline or progressive, with an optional APPn marker such as an EXIF orientation.

#include <cstdint>
#include <span>
#include <vector>

namespace ptm::test {

/// How encodeJpeg codes the picture.
struct JpegParams {
    int quality = 100;         ///< libjpeg quality, 1..100
    bool progressive = false;  ///< jpeg_simple_progression: several scans
    /// Payload of one APPn marker written after the start of frame (exifApp1 for an orientation);
    /// empty: none.
    std::vector<std::uint8_t> appPayload;
    int appMarker = 1;  ///< n of APPn (1: APP1, where EXIF lives)
};

/// A JPEG of w x h samples, `components` 1 (grey) or 3 (RGB) per pixel, rows top first.
std::vector<std::uint8_t> encodeJpeg(int w, int h, int components, std::span<const std::uint8_t> samples,
                                     const JpegParams& params = {});

/// An APP1 EXIF payload ("Exif\0\0" and a little-endian TIFF IFD) holding one Orientation tag.
std::vector<std::uint8_t> exifApp1(int orientation);

}  // namespace ptm::test
