// SPDX-License-Identifier: Apache-2.0
#pragma once
// Writing result images (relit frames, normal maps, albedo, coefficient images) from the tool.
// PNG / PPM / PFM are encoded by ptmkit::photo_io (ptm/photo_io/writer.hpp); EXR and TIFF go through the OpenImageIO
// bridge, loaded on demand (oiio_module.hpp). Every file is written atomically: encoded to memory, then
// ptm::writeFileAtomically.

#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace ptmkit {

/// Interleaved float samples, top row first, with optional channel names and attributes
/// (names/attributes are kept by EXR/TIFF only).
struct FloatImage {
    int width = 0, height = 0, channels = 0;
    std::vector<float> pixels;  ///< width * height * channels
    std::vector<std::string> channelNames;
    std::map<std::string, std::string> attributes;
};

enum class ImageType { Png, Ppm, Pfm, Exr, Tiff };

/// The type an output path asks for, from its extension (case-insensitive: .png .ppm .pgm
/// .pfm .exr .tif .tiff). UsageError for anything else, naming the path.
ImageType imageTypeFor(const std::string& path);
/// True for the types that keep floats (PFM, EXR, TIFF).
bool isFloatType(ImageType type);

/// Writes 8-bit samples (w*h*channels bytes). PNG/PPM keep them; float types get byte/255.
void writeImage8(const std::string& path, int width, int height, int channels, const std::uint8_t* data);

/// Writes float samples. PNG and PPM quantise clamp(v, 0, 1) to `integerBits` (8 or 16) bits,
/// rounding half up; PFM/EXR/TIFF store the floats as they are (EXR/TIFF as 32-bit float).
void writeImage(const std::string& path, const FloatImage& image, int integerBits = 8);

}  // namespace ptmkit
