// SPDX-License-Identifier: Apache-2.0
#pragma once
// Internal: one opener per codec (jpeg.cpp, png.cpp, tiff.cpp, pnm.cpp, pfm.cpp), chosen by
// extension in reader.cpp, and what they share: the input (a file or a buffer, both read through a
// FILE*) and the whole-image readers.
#include <cstdint>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "ptm/photo_io/reader.hpp"

namespace ptm::photo_io::detail {

struct FileCloser {
    void operator()(std::FILE* f) const { std::fclose(f); }
};
using File = std::unique_ptr<std::FILE, FileCloser>;
/// fopen for reading; ptm::Error naming the file and the reason.
File openFile(const std::string& path);

/// What a codec decodes: a file, or bytes in memory read through fmemopen, so every codec has one
/// FILE*-based path. `size` (the bytes it holds) bounds what a header may claim before any
/// allocation is made for it.
struct Input {
    std::string path;                                  // names the input in messages
    std::unique_ptr<std::vector<std::uint8_t>> bytes;  // the buffer `file` reads, when from memory
    File file;                                         // declared after `bytes`: closed before it is freed
    std::uint64_t size = 0;
};
Input fileInput(const std::string& path);
Input memoryInput(std::vector<std::uint8_t> bytes, std::string name);

/// Every row of `r`, decoded `band` rows at a time (0: a few MB per read) into a buffer that grows
/// as rows arrive, so a header claiming a huge picture costs only the rows its data holds.
/// ptm::Error naming the file when a genuine picture does not fit in memory.
std::vector<std::uint8_t> readAllRows(ImageReader& r, int band = 0);
/// The reader decoded whole and, for orientation > 1, turned upright (EXIF/TIFF semantics):
/// for rotations, and for interlaced PNGs whose passes need the whole picture (band = height).
std::unique_ptr<ImageReader> wholeImage(std::unique_ptr<ImageReader> r, int orientation, int band = 0);

std::unique_ptr<ImageReader> openJpeg(Input in);
std::unique_ptr<ImageReader> openPng(Input in);
std::unique_ptr<ImageReader> openTiff(Input in);  // null when built without libtiff
std::unique_ptr<ImageReader> openPnm(Input in);
std::unique_ptr<ImageReader> openPfm(Input in);

}  // namespace ptm::photo_io::detail
