// SPDX-License-Identifier: Apache-2.0
#pragma once
// Internal interface between the plugin's translation units: the reader and writer classes
// are created through these functions (the module's exported symbols and register.cpp).

#include <exception>
#include <string>

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>

#include "ptm/error.hpp"

/// File extensions, as the nullptr-terminated lists OIIO wants.
#define PTMKIT_PTM_INPUT_EXTENSIONS "ptm", "rti", nullptr
#define PTMKIT_PTM_OUTPUT_EXTENSIONS "ptm", "rti", nullptr

namespace ptmkit::oiio_ptm {

/// The format name OIIO knows the plugin by (and the prefix of the module's symbols).
inline constexpr const char* kFormatName = "ptm";

/// "ptmkit <version>", what `oiiotool --help` lists for the plugin.
const char* libraryVersion();

OIIO::ImageInput* createInput();
/// Whether a proxy open for reading holds a PTM or an HSH RTI, from its first bytes (what the reader's
/// valid_file(IOProxy*) answers; OIIO 2.4's ImageInput has no such virtual to call it through).
bool isPtmOrRti(OIIO::Filesystem::IOProxy* ioproxy);
OIIO::ImageOutput* createOutput();

/// The message to hand to errorfmt(): the error's text, naming `path` when the core did not
/// know which file it was working on (encoding, relighting).
inline std::string messageFor(const std::exception& e, const std::string& path) {
    if (const auto* pe = dynamic_cast<const ptm::Error*>(&e); pe && pe->file().empty() && !path.empty())
        return ptm::Error(pe->reason(), path, pe->field()).what();
    return e.what();
}

}  // namespace ptmkit::oiio_ptm
