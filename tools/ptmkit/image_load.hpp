#pragma once
// Decoding photos for `fit` and `lights` without OpenImageIO on the start-up path: JPEG (libjpeg,
// EXIF orientation applied), PNG 8/16-bit (libpng), TIFF 8/16-bit (libtiff, orientation tag
// applied), PNM (P5/P6).
// Other formats fall back to the OpenImageIO bridge (loaded on demand) as float images.
// Readers stream rows top-first so a fit can hold one band of each of N photos at a time.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "ptm/fit.hpp"

namespace ptmkit {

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

/// Opens a photo by its extension (.jpg .jpeg .png .tif .tiff .pgm .ppm .pnm; anything else via
/// OpenImageIO). ptm::Error naming the file for a missing, unreadable or unsupported file.
std::unique_ptr<ImageReader> openImage(const std::string& path);

/// A whole decoded photo.
struct Image {
    int width = 0, height = 0, channels = 0;
    ptm::SampleType type = ptm::SampleType::U8;
    std::vector<std::uint8_t> bytes;
    ptm::ImageView view() const;
};
Image loadImage(const std::string& path);

/// Whether a file name looks like a photo this loader reads (by extension, case-insensitive).
bool isPhotoFile(const std::string& path);

/// The photos of a folder (isPhotoFile, names containing "mask" left out) in natural order
/// (x.2 before x.10), as paths. ptm::Error when the folder cannot be read.
std::vector<std::string> listPhotos(const std::string& dir);

/// The EXIF orientation (1..8) in an APP1 Exif payload (starting at "Exif\0\0"), 1 if absent.
int exifOrientation(const std::uint8_t* data, std::size_t size);
/// Applies an EXIF orientation to packed pixels (pixelBytes per pixel); swaps w/h for 5..8.
std::vector<std::uint8_t> applyOrientation(const std::vector<std::uint8_t>& src, int& width, int& height,
                                           std::size_t pixelBytes, int orientation);

}  // namespace ptmkit
