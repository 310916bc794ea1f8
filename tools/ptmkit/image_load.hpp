// SPDX-License-Identifier: Apache-2.0
#pragma once
// The tool's photos: ptmkit::photo_io (photo_io/), with other formats (EXR, HDR, and TIFF when
// photo_io is built without libtiff) read through the OpenImageIO bridge, loaded on demand
// (image_load.cpp installs that fallback before main runs).

#include "ptm/photo_io.hpp"

namespace ptmkit {

using ptm::photo_io::applyOrientation;
using ptm::photo_io::exifOrientation;
using ptm::photo_io::Image;
using ptm::photo_io::ImageReader;
using ptm::photo_io::isPhotoFile;
using ptm::photo_io::listPhotos;
using ptm::photo_io::loadImage;
using ptm::photo_io::openImage;

}  // namespace ptmkit
