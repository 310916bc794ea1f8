// SPDX-License-Identifier: Apache-2.0
#pragma once
// A capture folder: its photos, in the order a light file (.lp) lists them.

#include <string>
#include <vector>

namespace ptm::photo_io {

/// Whether a file name looks like a photo (by extension, case-insensitive): .jpg .jpeg .png .tif
/// .tiff .pgm .ppm .pnm, and .exr .hdr, which openImage reads through its fallback opener.
bool isPhotoFile(const std::string& path);

/// The photos of a folder (isPhotoFile, names containing "mask" left out) in natural order
/// (x.2 before x.10), as paths. ptm::Error when the folder cannot be read.
std::vector<std::string> listPhotos(const std::string& dir);

}  // namespace ptm::photo_io
