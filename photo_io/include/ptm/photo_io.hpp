// SPDX-License-Identifier: Apache-2.0
#pragma once
// ptmkit::photo_io (optional library, PTMKIT_WITH_PHOTO_IO): photos decoded for fitting, images encoded.
#include "ptm/photo_io/exif.hpp"
#include "ptm/photo_io/folder.hpp"
#include "ptm/photo_io/reader.hpp"
#include "ptm/photo_io/stream.hpp"
#include "ptm/photo_io/writer.hpp"
