// SPDX-License-Identifier: Apache-2.0
#pragma once
// Image files encoded to bytes, the counterpart of reader.hpp's decoders: PNG 8/16-bit (libpng,
// 1..4 channels, tEXt chunks), PGM/PPM 8/16-bit and PFM floats. Samples are packed, rows top
// first; 16-bit samples host-endian. Write the bytes with ptm::writeFileAtomically.

#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace ptm::photo_io {

/// PNG of 8- or 16-bit samples, 1..4 channels (gray, gray+alpha, RGB, RGBA). `text` becomes tEXt
/// chunks (keyword of 1..79 characters -> Latin-1 text). ptm::Error for another layout.
std::vector<std::uint8_t> encodePng(int width, int height, int channels, int bits, const void* samples,
                                    const std::map<std::string, std::string>& text = {});

/// Binary PGM (1 channel) or PPM (3 channels) of 8- or 16-bit samples (16-bit: maxval 65535,
/// stored big-endian as the format requires). ptm::Error for another layout.
std::vector<std::uint8_t> encodePnm(int width, int height, int channels, int bits, const void* samples);

/// PFM of 1 or 3 float channels (little-endian, rows stored bottom-up as the format requires).
/// ptm::Error for another layout.
std::vector<std::uint8_t> encodePfm(int width, int height, int channels, const float* samples);

}  // namespace ptm::photo_io
