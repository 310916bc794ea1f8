// SPDX-License-Identifier: Apache-2.0
// The symbols OIIO looks up in ptm.imageio.so. Everything else in the module is hidden.
// OIIO silently ignores the module unless ptm_imageio_version equals its OIIO_PLUGIN_VERSION.
#include <OpenImageIO/export.h>
#include <OpenImageIO/imageio.h>

#include "ptm_imageio.hpp"

OIIO_PLUGIN_EXPORTS_BEGIN

OIIO_EXPORT int ptm_imageio_version = OIIO_PLUGIN_VERSION;

OIIO_EXPORT const char* ptm_imageio_library_version() { return ptmkit::oiio_ptm::libraryVersion(); }

OIIO_EXPORT OIIO::ImageInput* ptm_input_imageio_create() { return ptmkit::oiio_ptm::createInput(); }

OIIO_EXPORT const char* ptm_input_extensions[] = {PTMKIT_PTM_INPUT_EXTENSIONS};

OIIO_EXPORT OIIO::ImageOutput* ptm_output_imageio_create() { return ptmkit::oiio_ptm::createOutput(); }

OIIO_EXPORT const char* ptm_output_extensions[] = {PTMKIT_PTM_OUTPUT_EXTENSIONS};

OIIO_PLUGIN_EXPORTS_END
