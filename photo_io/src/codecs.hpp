#pragma once
// Internal: one opener per codec (jpeg.cpp, png.cpp, tiff.cpp, pnm.cpp, pfm.cpp), chosen by
// extension in reader.cpp, and what they share.
#include <cstdio>
#include <memory>
#include <string>

#include "ptm/photo_io/reader.hpp"

namespace ptm::photo_io::detail {

struct FileCloser {
    void operator()(std::FILE* f) const { std::fclose(f); }
};
using File = std::unique_ptr<std::FILE, FileCloser>;
/// fopen for reading; ptm::Error naming the file and the reason.
File openFile(const std::string& path);

/// The reader decoded whole and, for orientation > 1, turned upright (EXIF/TIFF semantics):
/// for rotations, and for interlaced PNGs whose passes need the whole picture.
std::unique_ptr<ImageReader> wholeImage(std::unique_ptr<ImageReader> r, int orientation);

std::unique_ptr<ImageReader> openJpeg(const std::string& path);
std::unique_ptr<ImageReader> openPng(const std::string& path);
std::unique_ptr<ImageReader> openTiff(const std::string& path);  // null when built without libtiff
std::unique_ptr<ImageReader> openPnm(const std::string& path);
std::unique_ptr<ImageReader> openPfm(const std::string& path);

}  // namespace ptm::photo_io::detail
