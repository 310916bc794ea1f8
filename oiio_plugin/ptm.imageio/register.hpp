// SPDX-License-Identifier: Apache-2.0
#pragma once
/// @file register.hpp
/// For programs that link the plugin code (target ptmkit::oiio_ptm) instead of loading
/// ptm.imageio.so through OIIO_LIBRARY_PATH.

namespace ptmkit::oiio_ptm {

/// Registers the "ptm" format (reading .ptm and HSH .rti, writing .ptm) with OpenImageIO in
/// this process, through OIIO::declare_imageio_format. Call once before opening PTMs; later
/// calls do nothing. Thread-safe.
void registerPtmFormat();

}  // namespace ptmkit::oiio_ptm
