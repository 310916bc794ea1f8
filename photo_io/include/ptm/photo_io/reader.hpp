// SPDX-License-Identifier: Apache-2.0
#pragma once
// Photos decoded row by row for fitting and light calibration: JPEG (libjpeg, EXIF orientation
// applied), PNG 8/16-bit (libpng), TIFF 8/16-bit and 32-bit float (libtiff, orientation tag
// applied), PGM/PPM (P5/P6) and PFM. Corrupt data is an error, never a silently grey-filled photo.
// Other formats go to a fallback opener the application may install (the ptmkit tool installs
// one backed by OpenImageIO); this library itself depends on the core and the codec libraries only.
// Readers stream rows top-first, so a fit can hold one band of each of N photos at a time.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "ptm/fit.hpp"

namespace ptm::photo_io {

/// A photo being decoded row by row. Samples are packed, 1 (gray) or 3 (RGB) channels, 8- or
/// 16-bit (host order) or 32-bit float; alpha is dropped, palettes expanded.
class ImageReader {
public:
    virtual ~ImageReader() = default;
    int width() const { return width_; }
    int height() const { return height_; }
    int channels() const { return channels_; }
    ptm::SampleType type() const { return type_; }
    std::size_t rowBytes() const;
    /// Decodes the next `rows` rows into dst (rows · rowBytes() bytes). ptm::Error naming the
    /// file on corrupt data or when reading past the last row.
    virtual void readRows(void* dst, int rows) = 0;
    const std::string& path() const { return path_; }

protected:
    std::string path_;
    int width_ = 0, height_ = 0, channels_ = 0;
    ptm::SampleType type_ = ptm::SampleType::U8;
};

/// Opens a photo by its extension (.jpg .jpeg .png .tif .tiff .pgm .ppm .pnm .pfm; anything else
/// through the fallback opener). ptm::Error naming the file for a missing, unreadable or
/// unsupported file.
std::unique_ptr<ImageReader> openImage(const std::string& path);

/// Decodes a photo held in memory (the codec chosen by `name`'s extension; `name` appears in
/// messages), as openImage does a file; no fallback opener. The reader keeps the bytes.
std::unique_ptr<ImageReader> openImageBytes(std::vector<std::uint8_t> bytes, const std::string& name);

/// Opens a photo in a format this library does not decode; null to leave it unsupported.
using FallbackOpener = std::unique_ptr<ImageReader> (*)(const std::string& path);
/// Installs the opener openImage uses for other extensions (none by default). Set it once,
/// before photos are opened (it is not synchronised with openImage).
void setFallbackOpener(FallbackOpener opener);

/// Rows served from memory: `bytes` holds h packed rows of w·c samples of type t.
std::unique_ptr<ImageReader> memoryReader(std::string path, int w, int h, int c, ptm::SampleType t,
                                          std::vector<std::uint8_t> bytes);

/// A whole decoded photo.
struct Image {
    int width = 0, height = 0, channels = 0;
    ptm::SampleType type = ptm::SampleType::U8;
    std::vector<std::uint8_t> bytes;
    ptm::ImageView view() const;
};
Image loadImage(const std::string& path);

}  // namespace ptm::photo_io
