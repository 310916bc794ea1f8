// SPDX-License-Identifier: Apache-2.0
#pragma once
// EXR/TIFF through the OpenImageIO bridge module, dlopen()ed on first use (never at start-up).
// Where the module is looked for, in order:
//   1. $PTMKIT_OIIO_BRIDGE (a path to the module),
//   2. beside the executable (the build tree),
//   3. <executable dir>/<bin-to-lib>/ptmkit/ (the install tree: <prefix>/lib/ptmkit/).

#include <string>

#include "image_save.hpp"

namespace ptmkit::oiio {

/// Whether the module can be loaded; `why` gets the reason when not.
bool available(std::string* why = nullptr);

/// Encodes as 32-bit float EXR/TIFF (by extension) and writes atomically. ptm::Error naming
/// the path when the module is missing or encoding fails.
void writeImage(const std::string& path, const FloatImage& image);

/// Reads any image OpenImageIO reads, as floats. ptm::Error naming the path on failure.
FloatImage readImage(const std::string& path);

}  // namespace ptmkit::oiio
