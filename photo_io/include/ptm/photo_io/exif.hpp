// SPDX-License-Identifier: Apache-2.0
#pragma once
// EXIF orientation: read from a JPEG's APP1 payload and applied to decoded pixels. TIFF's
// orientation tag uses the same codes (EXIF took them from TIFF).

#include <cstddef>
#include <cstdint>
#include <vector>

namespace ptm::photo_io {

/// The EXIF orientation (1..8) in an APP1 Exif payload (starting at "Exif\0\0"), 1 if absent.
int exifOrientation(const std::uint8_t* data, std::size_t size);
/// Applies an EXIF orientation to packed pixels (pixelBytes per pixel); swaps w/h for 5..8.
std::vector<std::uint8_t> applyOrientation(const std::vector<std::uint8_t>& src, int& width, int& height,
                                           std::size_t pixelBytes, int orientation);

}  // namespace ptm::photo_io
